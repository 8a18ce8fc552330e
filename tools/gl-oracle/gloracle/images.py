"""Texture images: PNG, JPEG and WebP decoded with Pillow (16-bit PNGs with
pypng, since Pillow narrows 16-bit colour PNGs to 8 bits), as RGBA float64
values in [0, 1] (UNORM: byte/255, 16-bit/65535); then, for sRGB inputs,
the exact sRGB transfer function on r, g, b (alpha stays linear), in
float64, before the values are cast to float32. Row 0 is the image's top
row as stored (glTF's UV (0, 0))."""

import io
import os

import numpy as np

from . import OracleError

MAX_SIDE = 16384


def srgb_to_linear(c):
    """The exact sRGB decoding function (IEC 61966-2-1), float64."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def png_bit_depth(data):
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 29 and data[12:16] == b"IHDR":
        return data[24]
    return None


def decode_png16(data, what):
    import png

    try:
        w, h, rows, info = png.Reader(bytes=data).asRGBA()
        arr = np.array([np.asarray(r, dtype=np.float64) for r in rows]).reshape(h, w, 4)
    except Exception as e:
        raise OracleError(f"{what}: cannot decode the 16-bit PNG: {e}")
    return arr / float(2 ** info["bitdepth"] - 1)


def decode(data, what):
    """RGBA float64 (h, w, 4) in [0, 1], and the format's name."""
    from PIL import Image

    if png_bit_depth(data) == 16:
        import struct

        w, h = struct.unpack(">II", data[16:24])
        if max(w, h) > MAX_SIDE:
            raise OracleError(f"{what}: {w}x{h}: one side above {MAX_SIDE}")
        return decode_png16(data, what), "PNG"
    try:
        im = Image.open(io.BytesIO(data))
        fmt = im.format
        if fmt not in ("PNG", "JPEG", "WEBP"):
            raise OracleError(f"{what}: {fmt} images are not supported (PNG, JPEG or WebP)")
        if max(im.size) > MAX_SIDE:
            raise OracleError(f"{what}: {im.size[0]}x{im.size[1]}: one side above {MAX_SIDE}")
        im.load()
    except OracleError:
        raise
    except Exception as e:
        raise OracleError(f"{what}: cannot decode the image: {e}")
    mode = im.mode
    if mode in ("I;16", "I;16B", "I;16L"):
        g = np.asarray(im, dtype=np.float64) / 65535.0
        return np.stack([g, g, g, np.ones_like(g)], axis=-1), fmt
    if mode == "1":
        im, mode = im.convert("L"), "L"
    if mode == "P" or mode == "PA":
        im = im.convert("RGBA")
        mode = "RGBA"
    if mode == "L":
        g = np.asarray(im, dtype=np.float64) / 255.0
        return np.stack([g, g, g, np.ones_like(g)], axis=-1), fmt
    if mode == "LA":
        ga = np.asarray(im, dtype=np.float64) / 255.0
        return np.stack([ga[..., 0], ga[..., 0], ga[..., 0], ga[..., 1]], axis=-1), fmt
    if mode == "RGB":
        rgb = np.asarray(im, dtype=np.float64) / 255.0
        return np.concatenate([rgb, np.ones(rgb.shape[:2] + (1,))], axis=-1), fmt
    if mode == "RGBA":
        return np.asarray(im, dtype=np.float64) / 255.0, fmt
    raise OracleError(f"{what}: pixel mode {mode} is not supported")


class Images:
    """Decoded images, cached by source; `texel_override` is a folder of
    PNG re-encodes of decoded texels (README: "Texel overrides")."""

    def __init__(self, texel_override=None):
        self.override = texel_override
        self.decoded = {}
        self.uploaded = {}

    def override_name(self, key):
        if key[0] == "gltf":
            return f"{os.path.basename(key[1])}.images{key[2]}.png"
        return f"{os.path.basename(key[1])}.png"

    def values(self, ref):
        """float64 RGBA of ref's image, decoded (sRGB or UNORM) per ref."""
        key = ref["image"]
        if key not in self.decoded:
            if key[0] == "file":
                from .gltf import read_file_bytes

                data = read_file_bytes(key[1], ref["what"])
            else:
                data = ref["load"]()
            what = ref["what"] if key[0] == "file" else ref["what"]
            raw, fmt = None, None
            if self.override:
                path = os.path.join(self.override, self.override_name(key))
                if os.path.exists(path):
                    from .gltf import read_file_bytes

                    raw, ofmt = decode(read_file_bytes(path, what), f"{path} (texel override)")
                    if ofmt != "PNG":
                        raise OracleError(f"{path}: a texel override must be a PNG")
            if raw is None:
                raw, fmt = decode(data, what)
                if fmt == "JPEG" and self.override:
                    path = os.path.join(self.override, self.override_name(key))
                    raise OracleError(f"{what}: a JPEG with --texel-override needs the PNG of its decoded texels at {path}")
            else:
                orig_size = None
                try:
                    from PIL import Image

                    orig_size = Image.open(io.BytesIO(data)).size
                except Exception:
                    pass
                if orig_size is not None and orig_size != (raw.shape[1], raw.shape[0]):
                    raise OracleError(f"{what}: its texel override is {raw.shape[1]}x{raw.shape[0]}, the image {orig_size[0]}x{orig_size[1]}")
            self.decoded[key] = raw
        raw = self.decoded[key]
        if ref["srgb"]:
            out = raw.copy()
            out[..., :3] = srgb_to_linear(raw[..., :3])
            return out
        return raw
