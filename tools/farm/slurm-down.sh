#!/usr/bin/env bash
# Stops the test cluster of tools/farm/slurm-up.sh: only the daemons named
# in its pid files, and only while that pid still runs the daemon named.
set -euo pipefail
dir=${GLINT_SLURM_DIR:-/tmp/glint-slurm}
for name in slurmd slurmctld munged; do
    p="$dir/$name.pid"
    if [ -f "$p" ]; then
        pid=$(cat "$p")
        if [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ]; then
            echo "slurm-down: stopping $name (pid $pid)" >&2
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ] && kill -9 "$pid" 2>/dev/null || true
        fi
        rm -f "$p"
    fi
done
