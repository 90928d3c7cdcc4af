#!/usr/bin/env bash
# Runs voxtree-bench-octree (this script builds nothing) and prints a
# side-by-side table: system x workload x op, ns/voxel and bytes/voxel, with
# ratios to the dense bitset, plus the issue's goals. Each workload runs in a
# process of its own (as the issue's figures were measured), so what one
# workload leaves in memory and caches does not slow the next (the block
# rows ran 40% slower, the bitset's too, after the random workload in one
# process).
#
# Usage: tests/bench/run-octree-bench.sh [--bin PATH] [--repetitions N] [--json FILE] [BENCHMARK ARGS...]
#   --bin PATH        the binary (default: build-bench/bench, then build/bench under the repository;
#                     or $VOXTREE_BENCH_BIN)
#   --repetitions N   passed on as --benchmark_repetitions=N
#   --json FILE       keep the JSON reports in FILE (one JSON array of the processes' reports;
#                     default: temporary files)
#   other arguments go to the binary, e.g. --benchmark_filter=shell/ (a filter picks the
#   benchmarks first; they then run one process per workload)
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
    -h|--help) sed -n '2,18p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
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

tmp="$(mktemp -d "${TMPDIR:-/tmp}/voxtree-bench-octree.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

# The benchmarks the arguments select, then one process per workload (the
# first part of a name) running exactly its own, in the binary's order.
filter=()
for a in "${extra[@]}"; do
  case "$a" in --benchmark_filter=*) filter=("$a") ;; esac
done
mapfile -t names < <("$bin" --benchmark_list_tests "${filter[@]}" | grep -E '^[^ ]+/[^ ]+$' || true)
if [ "${#names[@]}" -eq 0 ]; then
  echo "error: no benchmark matches ${filter[*]:-(no filter)}" >&2
  exit 2
fi
workloads=()
for n in "${names[@]}"; do
  w="${n%%/*}"
  case " ${workloads[*]} " in *" $w "*) ;; *) workloads+=("$w") ;; esac
done

others=()
for a in "${extra[@]}"; do
  case "$a" in --benchmark_filter=*) ;; *) others+=("$a") ;; esac
done
args=(--benchmark_format=console --benchmark_out_format=json)
if [ -n "$reps" ]; then
  args+=(--benchmark_repetitions="$reps")
fi

reports=()
for w in "${workloads[@]}"; do
  mine=()
  for n in "${names[@]}"; do
    [ "${n%%/*}" = "$w" ] && mine+=("$n")
  done
  alternation="$(IFS='|'; echo "${mine[*]}")"
  out="$tmp/$w.json"
  "$bin" "${args[@]}" --benchmark_out="$out" "--benchmark_filter=^($alternation)\$" "${others[@]}"
  reports+=("$out")
done
if [ -n "$json" ]; then
  python3 -c 'import json, sys; json.dump([json.load(open(p)) for p in sys.argv[2:]], open(sys.argv[1], "w"), indent=1)' \
    "$json" "${reports[@]}"
fi
python3 "$here/octree_bench_table.py" "${reports[@]}"
