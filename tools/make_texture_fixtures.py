"""Writes the small image fixtures of tests/texture_decode.rs that the
`image` crate cannot encode itself (CMYK and progressive JPEG, lossy WebP
with alpha, a palette PNG with transparency). Needs Pillow:

    python3 -m venv /tmp/pil && /tmp/pil/bin/pip install pillow
    /tmp/pil/bin/python tools/make_texture_fixtures.py

The tests check the decoded texels against the values written here (exactly
where the format is lossless, within a stated tolerance where it is lossy).
"""
from pathlib import Path
from PIL import Image

out = Path(__file__).resolve().parent.parent / "tests" / "data" / "textures"
out.mkdir(parents=True, exist_ok=True)

# 8x8 CMYK: quadrants red, green, blue, white (k = 0 everywhere).
cmyk = Image.new("CMYK", (8, 8))
quads = [(0, 255, 255, 0), (255, 0, 255, 0), (255, 255, 0, 0), (0, 0, 0, 0)]
for y in range(8):
    for x in range(8):
        cmyk.putpixel((x, y), quads[(y // 4) * 2 + (x // 4)])
cmyk.save(out / "cmyk.jpg", quality=100, subsampling=0)

# 16x16 progressive RGB JPEG of flat 8x8 blocks (lossy, but flat blocks
# survive to within a few levels).
prog = Image.new("RGB", (16, 16))
blocks = [(200, 40, 40), (40, 200, 40), (40, 40, 200), (128, 128, 128)]
for y in range(16):
    for x in range(16):
        prog.putpixel((x, y), blocks[(y // 8) * 2 + (x // 8)])
prog.save(out / "progressive.jpg", quality=100, subsampling=0, progressive=True)

# 16x16 lossy WebP with alpha: flat colour, alpha = 16*x (alpha is coded
# losslessly by default).
webp = Image.new("RGBA", (16, 16))
for y in range(16):
    for x in range(16):
        webp.putpixel((x, y), (60, 120, 180, 16 * x))
webp.save(out / "lossy_alpha.webp", quality=90, lossless=False, exact=True)

# 4x2 palette PNG with a tRNS chunk: index k has colour (30k, 255 - 30k, 7)
# and alpha 255 except index 3, alpha 0.
pal = Image.new("P", (4, 2))
palette = []
for k in range(8):
    palette += [30 * k, 255 - 30 * k, 7]
pal.putpalette(palette)
for y in range(2):
    for x in range(4):
        pal.putpixel((x, y), y * 4 + x)
pal.save(out / "palette.png", transparency=bytes([255, 255, 255, 0, 255, 255, 255, 255]))

for f in sorted(out.iterdir()):
    print(f.name, f.stat().st_size)
