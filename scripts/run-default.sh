#!/usr/bin/env bash
# Set-up, build, and the main job: the built-in default scenario (three-point bending of a fresh
# 8 cm stem to failure). Outputs go to out/default/ (or the folder given as first argument).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh" release
"$root/build/release/stemdem" run --out "${1:-$root/out/default}"
