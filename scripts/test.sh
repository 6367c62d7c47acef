#!/usr/bin/env bash
# Set-up, build, and the whole test suite (unit tests, validation against beam theory, examples,
# command line). `scripts/test.sh asan` does the same under AddressSanitizer + UBSan.
set -euo pipefail
preset="${1:-release}"
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/build.sh" "$preset"
cd "$root"
ctest --preset "$preset"
