#!/usr/bin/env bash
# Byte-identity guard: renders a fixed set of images, EXRs (with every AOV),
# tiles and merges with the given glint binary and writes one
# `sha256  name` line per output, sorted, to OUTFILE.
#
#   tools/identity/check.sh BINARY OUTFILE
#
# Compare two binaries by diffing their files, e.g. against today's main:
#
#   cargo build --release
#   tools/identity/check.sh target/release/glint /tmp/new.sha256
#   diff tools/identity/main-17e43e6.sha256 /tmp/new.sha256 && echo identical
#
# (`tools/identity/compare.sh` does those three steps.)
#
# Whole renders are hashed as written (glint records no time in them).
# Region and tile EXRs record `render_ms`, which varies from run to run:
# those are hashed by tools/identity/exr_pixels.py, which drops that one
# line from the header and hashes everything else (the other header
# attributes, chunk offsets relative to the header's end, the pixel data);
# their names end in `~norm`. The standard output of `--backend both`
# (the comparison report, no times) is hashed too; `--stats` JSON only by
# its field names (its values are times and memory).
#
# Runs with --threads 2 (any count must give the same bytes). Takes about
# a minute on 2 cores.
set -euo pipefail

if [ $# -ne 2 ]; then
    echo "usage: $0 BINARY OUTFILE" >&2
    exit 2
fi
bin=$(realpath "$1")
outfile=$(realpath -m "$2")
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/glint-identity.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
# Relative scene paths: the EXR header records the scene path as given.
ln -s "$repo/scenes" scenes
mkdir -p out

t=(--threads 2 --quiet)
small=(--width 128 --height 96)
aovs=(--aov depth,normal,albedo,triangle)
g() { "$bin" "$@"; }
# `--backend both` exits 3 when the comparison fails (shadows, area lights):
# that is its answer, not an error.
gb() { "$bin" "$@" || [ $? -eq 3 ]; }

# 1. Every scene in every model, both backends, PNG and EXR with all AOVs,
#    at a small size (the scene's own spp, shadows and lights).
for f in scenes/*.toml; do
    s=$(basename "$f" .toml)
    for m in flat gouraud phong; do
        for b in raytrace raster; do
            g render "$f" "${t[@]}" "${small[@]}" --shading $m --backend $b -o "out/m-$s-$m-$b.png"
            g render "$f" "${t[@]}" "${small[@]}" --shading $m --backend $b "${aovs[@]}" -o "out/m-$s-$m-$b.exr"
        done
    done
done

# 2. A few scenes at the size, model and settings their [render] table says.
for s in shading-models gouraud-star gouraud-miss webgl-directional webgl-point terms; do
    g render "scenes/$s.toml" "${t[@]}" -o "out/native-$s.png"
done
g render scenes/coloured-lights.toml "${t[@]}" --srgb -o out/native-coloured-lights-srgb.png
g render scenes/light-area.toml "${t[@]}" --width 240 --height 160 "${aovs[@]}" -o out/native-light-area.exr

# 3. --backend both (writes -raytrace, -raster and -diff; stdout is the report).
gb render scenes/gouraud-star.toml "${t[@]}" --width 160 --height 160 --backend both -o out/both-star.png > out/both-star.stdout
gb render scenes/light-area.toml "${t[@]}" "${small[@]}" --backend both "${aovs[@]}" -o out/both-area.exr > out/both-area.stdout
gb render scenes/shading-models.toml "${t[@]}" "${small[@]}" --spp 4 --backend both -o out/both-models-spp4.png > out/both-models-spp4.stdout

# 4. Four tiles of one render, merged to EXR and PNG; a pixel-bounds and a
#    crop-window region.
for i in 0 1 2 3; do
    g render scenes/light-area.toml "${t[@]}" --width 120 --height 80 "${aovs[@]}" --tile $i/4 -o "out/tile-$i-of-4.region.exr"
done
g merge out/tile-*-of-4.region.exr -o out/merged.exr 2>/dev/null
g merge out/tile-*-of-4.region.exr -o out/merged.png 2>/dev/null
g render scenes/light-area.toml "${t[@]}" --width 120 --height 80 "${aovs[@]}" -o out/merged-reference.exr
g render scenes/terms.toml "${t[@]}" "${small[@]}" "${aovs[@]}" --pixel-bounds 10,50,5,40 -o out/bounds.region.exr
g render scenes/terms.toml "${t[@]}" "${small[@]}" --backend raster --crop-window 0.25,0.75,0.1,0.9 -o out/crop-raster.region.exr
# the default output names of a tile and a region
g render scenes/terms.toml "${t[@]}" "${small[@]}" --tile 1/3
g render scenes/terms.toml "${t[@]}" "${small[@]}" --pixel-bounds 0,8,0,8
mv out/terms.tile-1-of-3.exr out/default-name-terms.tile-1-of-3.region.exr
mv out/terms.region.exr out/default-name-terms.region.exr

# 5. Supersampling, shadows, area sampling and seeds.
for s in coloured-lights gouraud-star shininess; do
    g render "scenes/$s.toml" "${t[@]}" "${small[@]}" --spp 4 --shadows -o "out/spp4-shadows-$s.png"
    g render "scenes/$s.toml" "${t[@]}" "${small[@]}" --spp 4 --shadows "${aovs[@]}" -o "out/spp4-shadows-$s.exr"
done
for a in auto grid jittered; do
    g render scenes/light-area.toml "${t[@]}" "${small[@]}" --area-sampling $a -o "out/area-$a.png"
    g render scenes/light-area.toml "${t[@]}" "${small[@]}" --area-sampling $a --no-shadows -o "out/area-$a-noshadows.png"
done
g render scenes/light-area.toml "${t[@]}" "${small[@]}" --seed 7 --spp 2 -o out/seed7.png
g render scenes/still.toml "${t[@]}" "${small[@]}" --spp 3 --seed 11 --backend raster -o out/still-raster-spp3.png

# 6. A glTF model rendered directly.
for b in raytrace raster; do
    for m in flat gouraud phong; do
        g render scenes/meshes/knot.glb "${t[@]}" --width 128 --height 96 --backend $b --shading $m -o "out/knot-$b-$m.png"
    done
    g render scenes/meshes/knot.glb "${t[@]}" --width 128 --height 96 --backend $b "${aovs[@]}" -o "out/knot-$b.exr"
done
g render scenes/meshes/knot.glb "${t[@]}" --width 96 --height 96 --spp 4 --shadows -o out/knot-spp4-shadows.png

# 7. `glint` with no command (writes out/default*.png in the current folder).
"$bin" > out/default.stdout 2>/dev/null

# 8. The --stats field names (the values are times and memory).
g render scenes/terms.toml "${t[@]}" "${small[@]}" --stats -o out/stats.png > out/stats.json
gb render scenes/terms.toml "${t[@]}" "${small[@]}" --stats --backend both -o out/stats-both.png > out/stats-both.json
for j in out/stats.json out/stats-both.json; do
    python3 -c '
import json, sys
def keys(v, p=""):
    if isinstance(v, dict):
        for k in sorted(v):
            yield from keys(v[k], p + "." + k)
    else:
        yield p
print("\n".join(keys(json.loads(open(sys.argv[1]).read().splitlines()[-1]))))
' "$j" > "$j.keys"
    rm "$j"
done

# Hashes.
cd out
{
    for f in *; do
        case "$f" in
            *.region.exr) echo "$(python3 "$here/exr_pixels.py" "$f")  $f~norm" ;;
            *) sha256sum "$f" ;;
        esac
    done
} | sort -k2 > "$outfile"
echo "$(wc -l < "$outfile") hashes -> $outfile" >&2
