#!/usr/bin/env bash
# Set-up, build, and the main job: the built-in default scenario (a 1 m^3 rock stopped by three
# felled logs held by stumps on a terrain grid, examples/rockfall/felled_logs_stop.toml). Outputs
# go to out/default/ (or the folder given as first argument).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh" release
"$root/build/release/stemdem" run --out "${1:-$root/out/default}"
