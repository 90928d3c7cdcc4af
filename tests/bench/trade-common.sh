# Sourced by the trade runners (run-voxelize-trade.sh, run-ao-trade.sh):
# finding the benchmark binary and the header line of their CSV files.
# Expects $root (the repository) to be set.

# find_bench_bin NAME [PATH]: prints PATH, or the first executable NAME in
# build-h/bench, build-bench/bench or build/bench under $root; exits 1 with
# a message when there is none.
find_bench_bin() {
  local name="$1" bin="${2:-}" candidate
  if [ -z "$bin" ]; then
    for candidate in "$root"/build-h/bench "$root"/build-bench/bench "$root"/build/bench; do
      if [ -x "$candidate/$name" ]; then bin="$candidate/$name"; break; fi
    done
  fi
  if [ -z "$bin" ] || [ ! -x "$bin" ]; then
    echo "$name not found; build it (ninja $name) or pass --bin" >&2
    exit 1
  fi
  printf '%s\n' "$bin"
}

# csv_header: the date, commit, cores and load the figures were taken at.
csv_header() {
  echo "# $(date -u +%Y-%m-%d) commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)," \
       "$(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
}
