#!/bin/sh
# Builds the Embree 3 anchor of the BVH benchmarks (bench-only, not part of
# glint): installs Debian's libembree-dev when it is missing, then compiles
# embree-bench.cpp with g++ -O2 into this folder.
#   tools/embree-bench/build.sh
set -eu
here=$(cd "$(dirname "$0")" && pwd)
if [ ! -f /usr/include/embree3/rtcore.h ]; then
    echo "installing libembree-dev (Embree 3)..." >&2
    if [ "$(id -u)" = 0 ]; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y libembree-dev >&2
    else
        sudo DEBIAN_FRONTEND=noninteractive apt-get install -y libembree-dev >&2
    fi
fi
# -ffp-contract=off: no fused multiply-adds, so that the rays computed here
# have the same bits as glint's (checked by the ray-set checksums).
g++ -O2 -std=c++17 -ffp-contract=off -Wall -Wextra -o "$here/embree-bench" \
    "$here/embree-bench.cpp" -lembree3 -lpthread
echo "$here/embree-bench"
