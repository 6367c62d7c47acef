#!/usr/bin/env bash
# Set-up, build, and the main job: the built-in default scenario (a 20 kg drop weight on a fresh
# 8 cm stem resting on two supports, examples/drop_weight_impact.toml). Outputs go to
# out/default/ (or the folder given as first argument).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh" release
"$root/build/release/stemdem" run --out "${1:-$root/out/default}"
