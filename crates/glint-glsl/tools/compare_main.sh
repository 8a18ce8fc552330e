#!/bin/sh
# Old (a git revision, default `main`) against new (this worktree) in ONE
# binary: the lecture's Phong program, 1 thread, interleaved rounds.
#
#   crates/glint-glsl/tools/compare_main.sh [REV]
#
# Copies REV's crates/glint-glsl and scenes/shaders into a scratch
# directory (renamed to version 0.0.0 so both copies can be linked), builds
# tools/compare_main.rs against both in release mode, and runs it.
set -eu
rev=${1:-main}
here=$(cd "$(dirname "$0")/.." && pwd)           # crates/glint-glsl
repo=$(cd "$here/../.." && pwd)
work=${TMPDIR:-/tmp}/glint-glsl-compare
rm -rf "$work/old" "$work/cmp"
mkdir -p "$work/old" "$work/cmp/src"
git -C "$repo" archive "$rev" crates/glint-glsl scenes/shaders | tar -x -C "$work/old"
sed -i 's/^version = .*/version = "0.0.0"/' "$work/old/crates/glint-glsl/Cargo.toml"
cat > "$work/cmp/Cargo.toml" <<TOML
[package]
name = "glint-glsl-compare"
version = "0.0.0"
edition = "2024"
publish = false

[workspace]

[dependencies]
old = { package = "glint-glsl", path = "$work/old/crates/glint-glsl" }
new = { package = "glint-glsl", path = "$here" }

[profile.release]
debug = 1
TOML
cp "$here/tools/compare_main.rs" "$work/cmp/src/main.rs"
cp "$repo/scenes/shaders/phong.vert" "$repo/scenes/shaders/phong.frag" "$work/cmp/src/"
cp "$repo/Cargo.lock" "$work/cmp/Cargo.lock" 2>/dev/null || true
cd "$work/cmp"
cargo build --release --offline 2>/dev/null || cargo build --release
echo "old = $rev ($(git -C "$repo" rev-parse --short "$rev")), new = $(git -C "$repo" rev-parse --short HEAD)$(git -C "$repo" diff --quiet || echo '+changes')"
./target/release/glint-glsl-compare
