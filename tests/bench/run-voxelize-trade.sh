#!/usr/bin/env bash
# Runs voxtree-voxelize-trade (this script builds nothing) on the bunny and
# writes the voxelization trade of issue 3 into tests/bench/results/:
# voxelize-trade.csv (raw), voxelize-trade.md (table) and voxelize-trade.svg
# (plot: time, solid voxels, bytes and distance against resolution per mode).
#
# Usage: tests/bench/run-voxelize-trade.sh [--bin PATH] [--repetitions N] [--resolutions LIST]
#                                          [--threads T] [--out DIR]
#   --bin PATH          the binary (default: build-h/bench, build-bench/bench, then build/bench
#                       under the repository; or $VOXTREE_TRADE_BIN)
#   --repetitions N     runs per point, the median is reported (default 5)
#   --resolutions LIST  default 64,100,128,256,512,1024 (100: the blog's ~1 m scene at 1 cm)
#   --out DIR           default tests/bench/results
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
# shellcheck source=trade-common.sh
. "$here/trade-common.sh"
bin="${VOXTREE_TRADE_BIN:-}"
reps=5
resolutions="64,100,128,256,512,1024"
threads=0
out="$here/results"

while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --repetitions|-r) reps="$2"; shift 2 ;;
    --resolutions) resolutions="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
bin="$(find_bench_bin voxtree-voxelize-trade "$bin")"

mkdir -p "$out"
csv="$out/voxelize-trade.csv"
{
  csv_header
  "$bin" --resolutions "$resolutions" --repetitions "$reps" --threads "$threads"
} | sed "s|$root/||g" > "$csv.tmp"
mv "$csv.tmp" "$csv"
python3 "$here/trade_plot.py" voxelize "$csv" "$out/voxelize-trade.md" "$out/voxelize-trade.svg"
cat "$out/voxelize-trade.md"
