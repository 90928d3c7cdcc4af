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
if [ -z "$bin" ]; then
  for candidate in "$root"/build-h/bench "$root"/build-bench/bench "$root"/build/bench; do
    if [ -x "$candidate/voxtree-voxelize-trade" ]; then bin="$candidate/voxtree-voxelize-trade"; break; fi
  done
fi
if [ -z "$bin" ] || [ ! -x "$bin" ]; then
  echo "voxtree-voxelize-trade not found; build it (ninja voxtree-voxelize-trade) or pass --bin" >&2
  exit 1
fi

mkdir -p "$out"
csv="$out/voxelize-trade.csv"
{
  echo "# $(date -u +%Y-%m-%d) commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)," \
       "$(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
  "$bin" --resolutions "$resolutions" --repetitions "$reps" --threads "$threads"
} | sed "s|$root/||g" > "$csv.tmp"
mv "$csv.tmp" "$csv"
python3 "$here/trade_plot.py" voxelize "$csv" "$out/voxelize-trade.md" "$out/voxelize-trade.svg"
cat "$out/voxelize-trade.md"
