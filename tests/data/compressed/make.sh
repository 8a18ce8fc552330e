#!/bin/sh
# Remakes the compressed test models from their originals (see README.md).
# Needs python3 and node/npx; gltf-transform is fetched by npx into its cache
# (no node_modules here).
set -eu
cd "$(dirname "$0")"
gt="npx --yes @gltf-transform/cli@4.5.1"
python3 make_parts.py parts.glb
for m in knot parts; do
  src=$m.glb
  [ "$m" = knot ] && src=../../../scenes/meshes/knot.glb
  $gt draco "$src" "$m-draco.glb"
  $gt meshopt "$src" "$m-meshopt.glb"
  $gt quantize "$src" "$m-quantized.glb"
done
# The sequential-connectivity Draco file (the lying-header tests patch its
# point count), for the small model only.
$gt draco parts.glb parts-draco-seq.glb --method sequential
