#!/usr/bin/env bash
# Builds glint (release), runs tools/identity/check.sh with it and diffs
# the hashes against those taken with main at 17e43e6. Exit status 0 when
# every output is byte-identical.
#
#   tools/identity/compare.sh [BINARY]     (default: target/release/glint)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
bin=${1:-}
if [ -z "$bin" ]; then
    (cd "$repo" && cargo build --release --bin glint)
    bin="$repo/target/release/glint"
fi
new=$(mktemp "${TMPDIR:-/tmp}/glint-identity.XXXXXX.sha256")
"$here/check.sh" "$bin" "$new"
if diff "$here/main-17e43e6.sha256" "$new"; then
    echo "identity: all $(wc -l < "$new") outputs byte-identical to main 17e43e6"
    rm "$new"
else
    echo "identity: outputs differ from main 17e43e6 (new hashes in $new)" >&2
    exit 1
fi
