#!/bin/sh
# scenes/still.toml (640x400, 16 spp, a 16-point area light with soft
# shadows) rendered by an old and a new glint, alternately, in one run:
#
#   benches/still_speed.sh OLD [NEW]
#
# OLD is the glint to compare against (e.g. built from an older main), NEW
# target/release/glint, or under $CARGO_TARGET_DIR (built here). Environment: THREADS (2), REPS (3),
# SCENE (scenes/still.toml; benches/phong-1280.toml is issue 12's
# shading-bound render: one 1280-triangle icosphere filling a 1024² frame,
# one point light, Phong, 1 spp, no shadows), SHADOW_1M=1 to also print the shadow-ray
# rates on the 1M-triangle mesh under still.toml's area light and the
# point light (examples/bvh_vs_embree; with Embree 3 when
# tools/embree-bench builds).
#
# Prints, per binary, the median render_ms and CPU seconds (user + sys of
# the process: on a shared machine wall time includes waiting for a
# core), the ratios old/new, whether the images are the same bytes, and
# the new binary's --stats time split (camera rays, shadow rays, shading)
# with its shadow-ray rate.
set -eu
cd "$(dirname "$0")/.."
OLD=${1:?usage: benches/still_speed.sh OLD_GLINT [NEW_GLINT] (OLD: a glint built from the main to compare against)}
bin=${CARGO_TARGET_DIR:-target}/release
NEW=${2:-$bin/glint}
THREADS=${THREADS:-2}
REPS=${REPS:-3}
SCENE=${SCENE:-scenes/still.toml}
if [ "$NEW" = "$bin/glint" ]; then
    cargo build --release --quiet --bin glint
fi
mkdir -p out
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg); threads $THREADS, $REPS reps"
echo "old: $OLD"
echo "new: $NEW ($(git rev-parse --short HEAD)$(git diff --quiet || echo ' modified'))"
python3 - "$OLD" "$NEW" "$THREADS" "$REPS" "$SCENE" <<'PY'
import json, os, resource, statistics, subprocess, sys
old, new, threads, reps, scene = sys.argv[1:6]
runs = {"old": [], "new": []}
for _ in range(int(reps)):
    for name, binary in (("old", old), ("new", new)):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run([binary, "render", scene, "--stats", "--threads", threads, "--quiet",
                              "-o", f"out/still-speed-{name}.png"], check=True,
                             capture_output=True, text=True).stdout
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        stats = json.loads(out.strip().splitlines()[-1])
        stats["cpu_s"] = cpu
        runs[name].append(stats)
med = lambda name, k: statistics.median(r[k] for r in runs[name])
print(f"{'':4} {'render ms':>11} {'CPU s':>8} {'camera rays':>12} {'shadow rays':>12}")
for name in runs:
    print(f"{name:4} {med(name, 'render_ms'):11.1f} {med(name, 'cpu_s'):8.2f} "
          f"{runs[name][0].get('camera_rays', runs[name][0].get('primary_rays')):12d} {runs[name][0]['shadow_rays']:12d}")
print(f"old/new: render {med('old', 'render_ms') / med('new', 'render_ms'):.2f}x, "
      f"CPU {med('old', 'cpu_s') / med('new', 'cpu_s'):.2f}x")
same = open("out/still-speed-old.png", "rb").read() == open("out/still-speed-new.png", "rb").read()
print("images:", "the same bytes" if same else "DIFFERENT")
r = runs["new"]
if "shadow_rays_ms" in r[0]:
    m = lambda k: statistics.median(x[k] for x in r)
    print(f"new --stats split of render_ms: camera rays {m('camera_rays_ms'):.0f} ms, "
          f"shadow rays {m('shadow_rays_ms'):.0f} ms, shading {m('shading_ms'):.0f} ms"
          + (f"; shadow rays {m('shadow_mrays_per_s'):.1f} Mrays/s "
             f"(shadow rays / time tracing them, wall share)"
             if all("shadow_mrays_per_s" in x for x in r) else ""))
PY
if [ "${SHADOW_1M:-0}" = 1 ]; then
    mesh=out/noisy-1000000.glb
    cargo build --release --quiet --example bvh_vs_embree --example write_noisy_glb
    [ -f "$mesh" ] || $bin/examples/write_noisy_glb "$mesh" 1000000 >/dev/null
    embree=""
    if tools/embree-bench/build.sh >/dev/null 2>&1; then
        embree="--embree tools/embree-bench/embree-bench"
    fi
    echo
    echo "1M triangles ($mesh), shadow rays from every camera hit (1024², 1 spp):"
    # shellcheck disable=SC2086
    $bin/examples/bvh_vs_embree --mesh "$mesh" --rays out/rays-1000000.bin \
        --threads "$THREADS" --reps "$REPS" --builders binned-sah $embree > out/still-speed-1m.txt
    grep -i 'shadow\|occluded\|Embree\|builder' out/still-speed-1m.txt | grep -v '^glint\.\|^embree\.'
fi
