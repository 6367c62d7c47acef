#!/usr/bin/env bash
# Parallel efficiency of campaigns: the wall time of one campaign run with 1 worker, with N
# workers, and (in an MPI build) with N MPI ranks of 1 worker each; each into a fresh folder,
# the result tables compared (they must be the same bytes).
#   bench/campaign_scaling.sh [CAMPAIGN.toml] [N]
# Default: 40 drop-weight impacts of bench/campaign_impacts.toml on 2 workers. Needs an idle
# machine: the speed-up is wall time against wall time.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
campaign="${1:-$root/bench/campaign_impacts.toml}"
n="${2:-2}"
stemdem="$root/build/release/stemdem"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
wall() {  # wall seconds of a command
  local start end
  start=$(date +%s.%N)
  "$@" > /dev/null
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }' 
}
t1=$(wall "$stemdem" campaign "$campaign" --out "$out/one" --jobs 1 --quiet)
tn=$(wall "$stemdem" campaign "$campaign" --out "$out/many" --jobs "$n" --quiet)
cmp "$out/one/results.csv" "$out/many/results.csv"
printf '1 worker:            %7.2f s\n' "$t1"
printf '%d workers:           %7.2f s   speed-up %.2f\n' "$n" "$tn" "$(awk -v a="$t1" -v b="$tn" 'BEGIN { print a / b }')"
if command -v mpirun > /dev/null && ldd "$stemdem" | grep -q libmpi; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  tm=$(wall mpirun --oversubscribe -n "$n" "$stemdem" campaign "$campaign" --out "$out/mpi" --jobs 1 --quiet)
  cmp "$out/one/results.csv" "$out/mpi/results.csv"
  printf '%d MPI ranks x 1:     %7.2f s   speed-up %.2f\n' "$n" "$tm" "$(awk -v a="$t1" -v b="$tm" 'BEGIN { print a / b }')"
fi
echo "result tables: the same bytes"
