#!/usr/bin/env python3
"""Side-by-side table of a voxtree-bench-octree JSON report (stdlib only).

Usage: octree_bench_table.py REPORT.json [REPORT.json ...]

Each REPORT.json is what voxtree-bench-octree writes with --benchmark_out=FILE
--benchmark_out_format=json (or prints with --benchmark_format=json);
several reports (run-octree-bench.sh runs one process per workload; its
--json file is a list of them) are read as one, the first one's context
kept, every one's load average shown.
Benchmarks are named <workload>/<op>/<system>. With --benchmark_repetitions
each cell is the median over the repetitions, with the half-range in percent.
"""

import json
import statistics
import sys

SYSTEMS = ["bitset", "voxtree", "openvdb", "octomap"]
WORKLOADS = ["random", "block", "block-aligned", "shell"]
OPS = ["insert", "insert-batch", "query", "iterate", "clear"]  # insert-batch: voxtree only, against the bitset's insert
BASELINE = "bitset"


def load(paths):
    context = None
    benchmarks = []
    for path in paths:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        for report in data if isinstance(data, list) else [data]:  # run-octree-bench.sh --json: a list
            if context is None:
                context = dict(report.get("context", {}))
                context["load_avgs"] = []
            context["load_avgs"].append(report.get("context", {}).get("load_avg", "?"))
            benchmarks += report.get("benchmarks", [])
    runs = {}  # (workload, op, system) -> {"values": {counter: [..]}, "error": str|None}
    for b in benchmarks:
        if b.get("run_type", "iteration") != "iteration":
            continue  # recompute aggregates from the repetitions ourselves
        name = b.get("run_name", b["name"]).split("/iterations:")[0]
        parts = name.split("/")
        if len(parts) != 3:
            continue
        entry = runs.setdefault(tuple(parts), {"values": {}, "error": None})
        if b.get("error_occurred"):
            entry["error"] = b.get("error_message", "error")
            continue
        for key, value in b.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                entry["values"].setdefault(key, []).append(float(value))
    return context or {}, runs


def fmt_load(l):
    """The 1-minute load average of a report's context."""
    return f"{l[0]:.2f}" if isinstance(l, list) and l and isinstance(l[0], (int, float)) else str(l)


def stat(runs, key, counter):
    """(median, half-range fraction, n) of a counter, or None."""
    entry = runs.get(key)
    if not entry or counter not in entry["values"]:
        return None
    vals = entry["values"][counter]
    med = statistics.median(vals)
    spread = (max(vals) - min(vals)) / 2 / med if med and len(vals) > 1 else 0.0
    return med, spread, len(vals)


def fmt_num(x):
    if x == 0:
        return "0"
    if abs(x) >= 100:
        return f"{x:.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    if abs(x) >= 0.1:
        return f"{x:.2f}"
    return f"{x:.2g}"


def cell(s, base, scale=1.0):
    if s is None:
        return None
    med, spread, n = s
    text = fmt_num(med * scale)
    if n > 1:
        text += f"±{spread * 100:.0f}%"
    if base is not None and base[0] > 0:
        text += f" ({fmt_ratio(med / base[0])})"
    return text


def fmt_ratio(r):
    if r >= 10:
        return f"{r:.0f}x"
    if r >= 0.01:
        return f"{r:.2g}x"
    return f"1/{1 / r:.0f}" if r > 0 else "0x"


def fmt_bytes(b):
    for unit, size in [("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)]:
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b:.0f} B"


def table(rows, header):
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    line = lambda r: "  ".join(str(c).ljust(w) if i < 2 else str(c).rjust(w) for i, (c, w) in enumerate(zip(r, widths)))
    out = [line(header), line(["-" * w for w in widths])]
    out += [line(r) for r in rows]
    return "\n".join(out)


def main(argv):
    if len(argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    context, runs = load(argv[1:])
    systems = [s for s in SYSTEMS if any(k[2] == s for k in runs)]
    errors = {}

    def err_ref(key):
        msg = runs[key]["error"]
        ref = errors.setdefault(msg, f"[{len(errors) + 1}]")
        return f"skipped {ref}"

    rows = []
    for w in WORKLOADS:
        if not any(k[0] == w for k in runs):
            continue
        for op in OPS:
            if not any(k[:2] == (w, op) for k in runs):
                continue
            base = stat(runs, (w, "insert" if op == "insert-batch" else op, BASELINE), "time_per_voxel")
            row = [w, f"{op} ns/voxel"]
            for s in systems:
                key = (w, op, s)
                if key in runs and runs[key]["error"]:
                    row.append(err_ref(key))
                else:
                    row.append(cell(stat(runs, key, "time_per_voxel"), base, 1e9) or "-")
            rows.append(row)
        base = stat(runs, (w, "insert", BASELINE), "bytes_per_voxel")
        rows.append([w, "bytes/voxel"] + [cell(stat(runs, (w, "insert", s), "bytes_per_voxel"), base) or "-"
                                          for s in systems])
        rows.append([w, "bytes total"] + [fmt_bytes(v[0]) if (v := stat(runs, (w, "insert", s), "bytes")) else "-"
                                          for s in systems])
    print()
    print(f"voxtree-bench-octree  {context.get('date', '')}  host {context.get('host_name', '?')}  "
          f"{context.get('num_cpus', '?')} CPUs  load avg {' then '.join(fmt_load(l) for l in context.get('load_avgs', ['?']))}  "
          f"benchmark library built as {context.get('library_build_type', '?')}")
    print("time: median CPU ns per voxel (±half-range over repetitions); (Nx) = ratio to the bitset in the same run")
    print("(each workload in a process of its own)")
    print()
    print(table(rows, ["workload", "op"] + systems))
    extra = []
    for w in WORKLOADS:
        v = stat(runs, (w, "insert", "voxtree"), "reserved_bytes_per_voxel")
        cap = stat(runs, (w, "insert", "voxtree"), "capacity_bytes_per_voxel")
        p = stat(runs, (w, "insert", "openvdb"), "pruned_bytes_per_voxel")
        if v or p:
            extra.append(f"  {w}: voxtree capacityBytes {fmt_num(cap[0]) if cap else '-'} B/voxel, "
                         f"reservedBytes {fmt_num(v[0]) if v else '-'} B/voxel; "
                         f"openvdb after tools::prune {fmt_num(p[0]) if p else '-'} B/voxel")
    latency = []
    for w in WORKLOADS:
        lat = stat(runs, (w, "latency", "machine"), "time_per_load")
        size = stat(runs, (w, "latency", "machine"), "buffer_bytes")
        ins = stat(runs, (w, "insert", "voxtree"), "time_per_voxel")
        if lat and size:
            per = f"; voxtree's insert takes {ins[0] / lat[0]:.1f} of them" if ins else ""
            latency.append(f"  {w}: {fmt_num(lat[0] * 1e9)} ns per dependent load through {fmt_bytes(size[0])}{per}")
    if latency:
        print("\nthe machine's cache-miss latency at each workload's size (a chase of dependent loads through a buffer "
              "of voxtree's capacityBytes(); latency/machine):")
        print("\n".join(latency))
    if extra:
        print("\nmemory detail (bytes per solid voxel):")
        print("\n".join(extra))

    pooled = []
    for w in WORKLOADS:
        for op, order in [("pooled", "insert order"), ("pooled-shuffled", "shuffled order")]:
            key = (w, op, "voxtree")
            if key not in runs or runs[key]["error"]:
                continue
            get = lambda c: stat(runs, key, c)
            fresh, churned, ratio = get("fresh_ns_per_voxel"), get("churned_ns_per_voxel"), get("churned_over_fresh")
            if fresh and churned and ratio:
                pooled.append([w, f"query ns/voxel, {order}", cell(fresh, None), cell(churned, None), cell(ratio, None)])
        key = (w, "pooled", "voxtree")
        if key in runs and not runs[key]["error"]:
            for label, c in [("bytes/voxel", "bytes_per_voxel"), ("capacity bytes/voxel", "capacity_bytes_per_voxel"),
                             ("reserved bytes/voxel", "reserved_bytes_per_voxel")]:
                f, ch = stat(runs, key, "fresh_" + c), stat(runs, key, "churned_" + c)
                if f and ch:
                    pooled.append([w, label, fmt_num(f[0]), fmt_num(ch[0]), f"{ch[0] / f[0]:.2f}"])
    if pooled:
        print("\nvoxtree pooled storage: query passes alternating between a fresh tree and one that had 90% "
              "deleted and reinserted (fastest pass of each)")
        print(table(pooled, ["workload", "metric", "fresh", "churned", "churned/fresh"]))

    # The goals, checked against this run.
    def t(w, op, s):
        v = stat(runs, (w, op, s), "time_per_voxel")
        return v[0] * 1e9 if v else None

    goals = []

    def goal(text, ok, detail):
        goals.append(f"  {'n/a ' if ok is None else 'MET ' if ok else 'MISS'}  {text}: {detail}")

    for w in ["shell", "block"]:
        for op in ["insert", "query"]:
            v, b = t(w, op, "voxtree"), t(w, op, BASELINE)
            ok = None if v is None or b is None else v <= 2 * b
            goal(f"{w} {op} within 2x of the bitset", ok,
                 f"{fmt_num(v)} vs {fmt_num(b)} ns = {v / b:.1f}x" if ok is not None else "not measured")
    for w, limit in [("shell", 2), ("random", 40)]:
        s = stat(runs, (w, "insert", "voxtree"), "bytes_per_voxel")
        c = stat(runs, (w, "insert", "voxtree"), "capacity_bytes_per_voxel")
        what = "1M " if w == "random" else ""
        goal(f"{w} {what}at most {limit} bytes per solid voxel", None if not s else s[0] <= limit and
             (not c or c[0] <= limit),
             (f"{fmt_num(s[0])} B/voxel (bytes())" + (f", {fmt_num(c[0])} B/voxel (capacityBytes())" if c else ""))
             if s else "not measured")
    v = t("random", "insert", "voxtree")
    lat = stat(runs, ("random", "latency", "machine"), "time_per_load")
    goal("random 1M insert under 100 ns per voxel", None if v is None else v < 100,
         (f"{fmt_num(v)} ns" + (f" (one dependent cache miss at the tree's size: {fmt_num(lat[0] * 1e9)} ns)"
                                if lat else "")) if v is not None else "not measured")
    v = t("random", "insert-batch", "voxtree")
    if v is not None:
        goal("random 1M batch insert, setSolid(span) (not the per-voxel goal), under 100 ns per voxel", v < 100,
             f"{fmt_num(v)} ns")
    for w in ["block", "block-aligned"]:
        s = stat(runs, (w, "insert", "voxtree"), "bytes")
        goal(f"dense 128^3 {w} collapsed under 1 KiB", None if not s else s[0] < 1024,
             f"{s[0]:.0f} bytes" if s else "not measured")
    for w in ["random", "shell"]:
        for op, order in [("pooled", "insert order"), ("pooled-shuffled", "shuffled order")]:
            r = stat(runs, (w, op, "voxtree"), "churned_over_fresh")
            if r is None:
                continue
            f = stat(runs, (w, op, "voxtree"), "fresh_ns_per_voxel")[0]
            c = stat(runs, (w, op, "voxtree"), "churned_ns_per_voxel")[0]
            goal(f"{w} pooled query time independent of history, {order} (within 10%)", abs(r[0] - 1) <= 0.10,
                 f"fresh {fmt_num(f)} ns, churned {fmt_num(c)} ns, churned/fresh {r[0]:.2f}")
    print("\ngoals (voxtree):")
    print("\n".join(goals))

    if errors:
        print()
        for msg, ref in errors.items():
            print(f"{ref} {msg}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
