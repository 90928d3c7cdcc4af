#!/usr/bin/env bash
# Runs voxtree-bench-octree (this script builds nothing) and prints a
# side-by-side table: system x workload x op, ns/voxel and bytes/voxel, with
# ratios to the dense bitset, plus the issue's goals.
#
# Usage: tests/bench/run-octree-bench.sh [--bin PATH] [--repetitions N] [--json FILE] [BENCHMARK ARGS...]
#   --bin PATH        the binary (default: build-bench/bench, then build/bench under the repository;
#                     or $VOXTREE_BENCH_BIN)
#   --repetitions N   passed on as --benchmark_repetitions=N
#   --json FILE       keep the JSON report in FILE (default: a temporary file)
#   other arguments go to the binary, e.g. --benchmark_filter=shell/
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="${VOXTREE_BENCH_BIN:-}"
reps=""
json=""
extra=()

while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --bin=*) bin="${1#*=}"; shift ;;
    --repetitions|-r) reps="$2"; shift 2 ;;
    --repetitions=*) reps="${1#*=}"; shift ;;
    --json) json="$2"; shift 2 ;;
    --json=*) json="${1#*=}"; shift ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) extra+=("$1"); shift ;;
  esac
done

if [ -z "$bin" ]; then
  for candidate in "$root/build-bench/bench/voxtree-bench-octree" "$root/build/bench/voxtree-bench-octree"; do
    if [ -x "$candidate" ]; then
      bin="$candidate"
      break
    fi
  done
fi
if [ -z "$bin" ] || [ ! -x "$bin" ]; then
  echo "error: voxtree-bench-octree not found; build it first" \
       "(ninja -C build-bench voxtree-bench-octree) or pass --bin PATH" >&2
  exit 2
fi

if [ -z "$json" ]; then
  json="$(mktemp "${TMPDIR:-/tmp}/voxtree-bench-octree.XXXXXX.json")"
  trap 'rm -f "$json"' EXIT
fi

args=(--benchmark_format=console --benchmark_out="$json" --benchmark_out_format=json)
if [ -n "$reps" ]; then
  args+=(--benchmark_repetitions="$reps")
fi

"$bin" "${args[@]}" "${extra[@]}"
python3 "$here/octree_bench_table.py" "$json"
