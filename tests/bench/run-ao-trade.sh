#!/usr/bin/env bash
# Runs voxtree-bench-ao (this script builds nothing) on the bunny voxelized in
# solid mode and writes the ambient occlusion trade of issue 4 into
# tests/bench/results/: ao-trade.csv (raw), ao-trade.md (table) and
# ao-trade.svg (plot: mean absolute error against time, and against K / C).
#
# Usage: tests/bench/run-ao-trade.sh [--bin PATH] [--resolution N] [--repetitions N] [--rays LIST]
#                                    [--cones LIST] [--distance D] [--threads T] [--out DIR]
#   --bin PATH        the binary (default: build-h/bench, build-bench/bench, then build/bench under
#                     the repository; or $VOXTREE_BENCH_AO_BIN)
#   --resolution N    bunny resolution (default 256)
#   --repetitions N   runs per point, median reported (default 3; points over 20 s run once)
#   --rays LIST       K values (default 1,4,16,64,256,1024; the reference is K = 1024, seed 1)
#   --cones LIST      C values (default 1,3,6,12,24,48)
#   --out DIR         default tests/bench/results
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
# shellcheck source=trade-common.sh
. "$here/trade-common.sh"
bin="${VOXTREE_BENCH_AO_BIN:-}"
resolution=256
reps=3
rays="1,4,16,64,256,1024"
cones="1,3,6,12,24,48"
distance=32
threads=0
out="$here/results"

while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --resolution) resolution="$2"; shift 2 ;;
    --repetitions|-r) reps="$2"; shift 2 ;;
    --rays) rays="$2"; shift 2 ;;
    --cones) cones="$2"; shift 2 ;;
    --distance) distance="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
bin="$(find_bench_bin voxtree-bench-ao "$bin")"

mkdir -p "$out"
csv="$out/ao-trade.csv"
{
  csv_header
  "$bin" --mesh "$root/resources/meshes/bunny.obj" --resolution "$resolution" --reference 1024 \
    --distance "$distance" --threads "$threads" --repetitions "$reps" --rays "$rays" --cones "$cones" --csv
} | sed "s|$root/||g" > "$csv.tmp"
mv "$csv.tmp" "$csv"
python3 "$here/trade_plot.py" ao "$csv" "$out/ao-trade.md" "$out/ao-trade.svg"
cat "$out/ao-trade.md"
