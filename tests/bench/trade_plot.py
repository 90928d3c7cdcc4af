#!/usr/bin/env python3
"""Markdown tables and SVG plots of the voxelization and ambient occlusion
trades, from the CSV of voxtree-voxelize-trade or voxtree-bench-ao --csv.
Standard library only (no matplotlib on the build machines): the SVG is
written by hand.

  trade_plot.py voxelize IN.csv OUT.md OUT.svg
  trade_plot.py ao IN.csv OUT.md OUT.svg
"""
import csv
import math
import sys

COLOURS = {"conservative": "#1f77b4", "thin": "#2ca02c", "solid": "#d62728",
           "rays": "#1f77b4", "cones": "#d62728", "sky": "#2ca02c"}


def read(path):
    comments, rows = [], []
    with open(path) as f:
        lines = [l for l in f if l.strip()]
    comments = [l[1:].strip() for l in lines if l.startswith("#")]
    rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
    return comments, rows


def fmt(v, digits=3):
    v = float(v)
    if v == 0:
        return "0"
    if abs(v) >= 1e6 or abs(v) < 1e-3:
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}" if abs(v) < 1000 else f"{v:,.0f}"


def tick(v):
    """Axis label: 3 significant digits, k / M / G suffixes, no exponent above 1e-3."""
    v = float(v)
    if v == int(v) and abs(v) < 10000:
        return str(int(v))
    for div, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(v) >= div:
            return f"{v / div:.3g}{suffix}"
    if v == 0 or abs(v) >= 1e-3:
        return f"{v:.3g}"
    return f"{v:.0e}"


def ms(v):
    v = float(v)
    return f"{v:,.0f}" if v >= 100 else (f"{v:.1f}" if v >= 10 else f"{v:.2f}")


def human_bytes(n):
    n = float(n)
    for unit in ["B", "KiB", "MiB", "GiB"]:
        if n < 1024 or unit == "GiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024


class Svg:
    def __init__(self, width, height):
        self.w, self.h, self.parts = width, height, []

    def add(self, s):
        self.parts.append(s)

    def text(self, x, y, s, size=11, anchor="middle", rotate=None, weight="normal"):
        tr = f' transform="rotate({rotate} {x:.1f} {y:.1f})"' if rotate else ""
        s = s.replace("&", "&amp;").replace("<", "&lt;")
        self.add(f'<text x="{x:.1f}" y="{y:.1f}" font-size="{size}" text-anchor="{anchor}" '
                 f'font-weight="{weight}" font-family="sans-serif"{tr}>{s}</text>')

    def render(self):
        return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.w}" height="{self.h}" '
                f'viewBox="0 0 {self.w} {self.h}">\n<rect width="100%" height="100%" fill="white"/>\n'
                + "\n".join(self.parts) + "\n</svg>\n")


def log_ticks(lo, hi):
    a, b = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    return [10.0 ** e for e in range(a, b + 1)]


def panel(svg, x0, y0, w, h, title, xlabel, ylabel, series, xlog=True, ylog=True, xticks=None, labels=False,
          yrange=None):
    """series: list of (name, colour, [(x, y, label)]) drawn as lines with markers."""
    pts = [(x, y) for _, _, p in series for x, y, _ in p if (not ylog or y > 0) and (not xlog or x > 0)]
    if not pts:
        return
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    xlo, xhi = min(xs), max(xs)
    ylo, yhi = min(ys), max(ys)
    if yrange:
        ylo, yhi = yrange
        yt = [ylo + i * (yhi - ylo) / 5 for i in range(6)]
    elif ylog:
        yt = log_ticks(ylo, yhi)
        ylo, yhi = yt[0], yt[-1]
    else:
        span = (yhi - ylo) or 1.0
        ylo, yhi = ylo - 0.05 * span, yhi + 0.05 * span
        yt = [ylo + i * (yhi - ylo) / 4 for i in range(5)]
    if xlog:
        xlo, xhi = xlo / 1.15, xhi * 1.15
    fx = (lambda v: math.log(v)) if xlog else (lambda v: v)
    fy = (lambda v: math.log(v)) if ylog else (lambda v: v)

    def px(v):
        return x0 + (fx(v) - fx(xlo)) / ((fx(xhi) - fx(xlo)) or 1) * w

    def py(v):
        return y0 + h - (fy(v) - fy(ylo)) / ((fy(yhi) - fy(ylo)) or 1) * h

    svg.add(f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="#444"/>')
    svg.text(x0 + w / 2, y0 - 8, title, 12, weight="bold")
    svg.text(x0 + w / 2, y0 + h + 32, xlabel)
    svg.text(x0 - 48, y0 + h / 2, ylabel, rotate=-90)
    for t in yt:
        y = py(t)
        svg.add(f'<line x1="{x0}" y1="{y:.1f}" x2="{x0 + w}" y2="{y:.1f}" stroke="#ddd"/>')
        svg.text(x0 - 4, y + 4, tick(t), 10, anchor="end")
    for t in (xticks or sorted(set(xs))):
        if not xlo <= t <= xhi:
            continue
        x = px(t)
        svg.add(f'<line x1="{x:.1f}" y1="{y0}" x2="{x:.1f}" y2="{y0 + h}" stroke="#eee"/>')
        svg.text(x, y0 + h + 14, tick(t), 10)
    for i, (name, colour, p) in enumerate(series):
        p = [q for q in p if (not ylog or q[1] > 0)]
        if not p:
            continue
        path = " ".join(f"{'M' if j == 0 else 'L'}{px(x):.1f},{py(y):.1f}" for j, (x, y, _) in enumerate(p))
        dash = ' stroke-dasharray="5 3"' if len(colour) == 9 else ""  # translucent colours: secondary series
        svg.add(f'<path d="{path}" fill="none" stroke="{colour}" stroke-width="1.8"{dash}/>')
        for x, y, lab in p:
            svg.add(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}"/>')
            if labels and lab:
                svg.text(px(x) + 5, py(y) - 5, lab, 9, anchor="start")
        # Legend to the right of the panel, clear of the data.
        svg.add(f'<line x1="{x0 + w + 6}" y1="{y0 + 10 + 14 * i}" x2="{x0 + w + 22}" y2="{y0 + 10 + 14 * i}" '
                f'stroke="{colour}" stroke-width="2"{dash}/>')
        svg.text(x0 + w + 25, y0 + 14 + 14 * i, name, 10, anchor="start")


def voxelize(csv_in, md_out, svg_out):
    comments, rows = read(csv_in)
    modes = ["conservative", "thin", "solid"]
    out = [f"<!-- written by tests/bench/trade_plot.py from {csv_in.split('/')[-1]} -->", ""]
    out += [f"{c}" for c in comments] + [""]
    out.append("| resolution | voxel size | mode | wall time (median) | min..max (ms) | CPU time (median) | "
               "solid voxels | octree bytes | bytes/voxel | volume error | measured voxels | "
               "max distance (voxels) | mean distance (voxels) |")
    out.append("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        sampled = int(r["measured_voxels"]) < int(r["population"])
        out.append("| {res} | {vs} | {mode} | {t} ms | {tmin}..{tmax} | {cpu} ms | {solid:,} | {bytes} | {bpv} | {verr} | "
                   "{meas:,}{of} | {dmax:.3f} | {dmean:.3f} |".format(
                       res=r["resolution"], vs=fmt(r["voxel_size"], 3), mode=r["mode"],
                       t=ms(1000 * float(r["seconds"])), tmin=ms(1000 * float(r["seconds_min"])),
                       tmax=ms(1000 * float(r["seconds_max"])), cpu=ms(1000 * float(r["cpu_seconds"])), solid=int(r["solid_voxels"]),
                       bytes=human_bytes(r["bytes"]), bpv=fmt(float(r["bytes"]) / max(1, int(r["solid_voxels"])), 2),
                       verr=f"{100 * float(r['volume_rel_error']):+.2g}%", meas=int(r["measured_voxels"]),
                       of=f" of {int(r['population']):,}" if sampled else "",
                       dmax=float(r["dist_max"]), dmean=float(r["dist_mean"])))
    open(md_out, "w").write("\n".join(out) + "\n")

    res = sorted({int(r["resolution"]) for r in rows})

    def series(key, scale=1.0):
        return [(m, COLOURS[m], [(int(r["resolution"]), scale * float(r[key]), "") for r in rows if r["mode"] == m])
                for m in modes]

    svg = Svg(1080, 640)
    pw, ph = 360, 200
    panel(svg, 80, 40, pw, ph, "time (median, ms; dashed: CPU, all threads)", "resolution (voxels across)", "ms",
          series("seconds", 1000) + [(m + " CPU", COLOURS[m] + "88", p) for m, _, p in series("cpu_seconds", 1000)],
          xticks=res)
    panel(svg, 580, 40, pw, ph, "solid voxels", "resolution", "voxels", series("solid_voxels"), xticks=res)
    panel(svg, 80, 360, pw, ph, "octree bytes", "resolution", "bytes", series("bytes"), xticks=res)
    dist = [(m + " max", COLOURS[m], [(int(r["resolution"]), float(r["dist_max"]), "") for r in rows
                                      if r["mode"] == m]) for m in modes]
    dist += [(m + " mean", COLOURS[m] + "88", [(int(r["resolution"]), float(r["dist_mean"]), "") for r in rows
                                               if r["mode"] == m]) for m in modes]
    panel(svg, 580, 360, pw, ph, "distance voxel centre -> mesh (voxels; dashed: mean)", "resolution", "voxels", dist,
          ylog=False, xticks=res, yrange=(0.0, 1.2))
    open(svg_out, "w").write(svg.render())


def ao(csv_in, md_out, svg_out):
    comments, rows = read(csv_in)
    out = [f"<!-- written by tests/bench/trade_plot.py from {csv_in.split('/')[-1]} -->", ""]
    out += comments + [""]
    out.append("| mode | parameter | wall s (median) | min..max | CPU s (median) | faces | mean AO | "
               "MAE vs reference |")
    out.append("|---|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        out.append(f"| {r['mode']} | {r['parameter']} | {float(r['wall']):.3f} | {float(r['wall_min']):.3f}.."
                   f"{float(r['wall_max']):.3f} | {float(r['cpu']):.3f} | {int(r['faces']):,} | "
                   f"{float(r['mean']):.4f} | {float(r['mae']):.4f} |")
    open(md_out, "w").write("\n".join(out) + "\n")
    svg = Svg(1080, 420)
    series = []
    for m in ["rays", "cones", "sky"]:
        p = [(float(r["cpu"]), float(r["mae"]), r["parameter"]) for r in rows
             if r["mode"] == m and float(r["mae"]) > 0]
        if p:
            series.append((m, COLOURS[m], sorted(p)))
    panel(svg, 80, 40, 360, 300, "error against time", "CPU seconds, all threads (median)", "mean absolute error",
          series,
          xticks=log_ticks(min(x for _, _, p in series for x, _, _ in p), max(x for _, _, p in series for x, _, _ in p)),
          labels=True)
    by_param = []
    for m, key in [("rays", "K="), ("cones", "C=")]:
        p = [(float(r["parameter"].split("=")[1].split()[0]), float(r["mae"]), "") for r in rows
             if r["mode"] == m and r["parameter"].startswith(key) and float(r["mae"]) > 0]
        if p:
            by_param.append((f"{m} ({key[0]})", COLOURS[m], sorted(p)))
    panel(svg, 580, 40, 360, 300, "error against K (rays) and C (cones)", "K or C", "mean absolute error",
          by_param, xticks=[4.0 ** e for e in range(0, 1 + int(math.log(max(x for _, _, p in by_param
                                                                              for x, _, _ in p), 4) + 0.5))])
    open(svg_out, "w").write(svg.render())


if __name__ == "__main__":
    if len(sys.argv) != 5 or sys.argv[1] not in ("voxelize", "ao"):
        sys.exit(__doc__)
    {"voxelize": voxelize, "ao": ao}[sys.argv[1]](*sys.argv[2:])
