#!/bin/sh
# glint's BVH against Embree 3 and against an older glint, in one run:
#
#   benches/vs_embree.sh [TRIANGLES ...]          (default: 1000000 4000000)
#
# Environment: THREADS (2), REPS (5), OLD (an older glint binary to compare
# `glint render --stats` against; none by default,
# skipped when missing), BUILDERS (the example's --builders list).
#
# For each size it makes the noise-displaced sphere (examples/write_noisy_glb)
# if missing, then prints:
# 1. the side-by-side table of examples/bvh_vs_embree: every builder and
#    Embree 3 (tools/embree-bench) on the same mesh, camera rays and shadow
#    rays, with ratios;
# 2. the memory of a fresh process that loads the mesh and builds once
#    (peak RSS, heap peak), per builder;
# 3. benches/primary-rays.toml on that mesh rendered by OLD and by this
#    glint, alternately, REPS times each: median build, render, peak RSS,
#    and whether the images are the same bytes.
set -eu
cd "$(dirname "$0")/.."
THREADS=${THREADS:-2}
REPS=${REPS:-5}
OLD=${OLD:-}
BUILDERS=${BUILDERS:-binned-sah,obvhs-medium}
SIZES=${*:-1000000 4000000}

tools/embree-bench/build.sh >/dev/null
cargo build --release --quiet --bin glint --example bvh_vs_embree --example write_noisy_glb
bin=${CARGO_TARGET_DIR:-target}/release
mkdir -p out
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg); threads $THREADS, $REPS reps"
echo "commit: $(git rev-parse --short HEAD)$(git diff --quiet || echo ' (modified)')"

for n in $SIZES; do
    mesh=out/noisy-$n.glb
    [ -f "$mesh" ] || $bin/examples/write_noisy_glb "$mesh" "$n" >/dev/null
    # The primary-ray scene (camera, light) on this mesh.
    scene=out/primary-rays-$n.toml
    sed "s#\"../out/noisy.glb\"#\"$(pwd)/$mesh\"#" benches/primary-rays.toml > "$scene"
    echo
    echo "=== $mesh ==="
    $bin/examples/bvh_vs_embree --scene "$scene" --mesh "$mesh" --rays "out/rays-$n.bin" \
        --embree tools/embree-bench/embree-bench --threads "$THREADS" --reps "$REPS" \
        --builders "$BUILDERS" > "out/vs-embree-$n.txt"
    grep -v '^glint\.\|^embree\.' "out/vs-embree-$n.txt"
    echo "(every figure: out/vs-embree-$n.txt)"

    echo
    echo "fresh process, load + one build:"
    for b in $(echo "$BUILDERS" | tr ',' ' '); do
        case "$b" in *=*) continue ;; esac
        $bin/examples/bvh_vs_embree --scene "$scene" --mesh "$mesh" --threads "$THREADS" --build-only "$b" 2>/dev/null |
            awk -v b="$b" '{ v[$1] = $2 } END {
                printf "  %-14s build %7.1f ms (cpu %7.1f)  peak RSS %6.1f B/tri  heap peak %6.1f B/tri (build scratch %5.1f)  at rest %5.1f B/tri\n",
                    b, v["build_only.build_ms"], v["build_only.build_cpu_ms"], v["build_only.peak_rss_bytes_per_tri"],
                    v["build_only.heap_peak_bytes_per_tri"], v["build_only.build_scratch_peak_bytes_per_tri"],
                    v["build_only.at_rest_bytes_per_tri"] }'
    done

    if [ -x "$OLD" ]; then
        echo
        echo "glint render benches/primary-rays.toml --stats on $mesh, $OLD vs this build:"
        : > "out/render-old-$n.jsonl"
        : > "out/render-new-$n.jsonl"
        i=0
        while [ "$i" -lt "$REPS" ]; do
            "$OLD" render "$scene" --stats --threads "$THREADS" --quiet -o "out/render-old-$n.png" | tail -1 >> "out/render-old-$n.jsonl"
            $bin/glint render "$scene" --stats --threads "$THREADS" --quiet -o "out/render-new-$n.png" | tail -1 >> "out/render-new-$n.jsonl"
            i=$((i + 1))
        done
        python3 - "$n" <<'EOF'
import json, statistics, sys
n = sys.argv[1]
rows = {}
for name in ["old", "new"]:
    runs = [json.loads(l) for l in open(f"out/render-{name}-{n}.jsonl")]
    med = lambda k: statistics.median(r[k] for r in runs)
    rows[name] = dict(build=med("build_ms"), render=med("render_ms"), total=med("total_ms"),
                      rss=med("peak_rss_mb") * 2**20 / runs[0]["triangles"],
                      rest=(runs[0]["accel_bytes"] + runs[0]["geometry_bytes"]) / runs[0]["triangles"])
print(f"  {'':4} {'build ms':>10} {'render ms':>10} {'total ms':>10} {'peak RSS B/tri':>15} {'at rest B/tri':>14}")
for name, r in rows.items():
    print(f"  {name:4} {r['build']:10.1f} {r['render']:10.1f} {r['total']:10.1f} {r['rss']:15.1f} {r['rest']:14.1f}")
o, w = rows["old"], rows["new"]
print(f"  old/new: build {o['build'] / w['build']:.2f}x, render {o['render'] / w['render']:.2f}x, total {o['total'] / w['total']:.2f}x")
EOF
        if cmp -s "out/render-old-$n.png" "out/render-new-$n.png"; then
            echo "  images: the same bytes"
        else
            echo "  images: DIFFERENT"
        fi
    fi
done
