"""Accuracy versus time: a table and a picture from a pytest-benchmark JSON of
bench/test_accuracy.py (and bench/test_peers.py, whose rows go in a table of their own).

    python bench/report.py RESULTS.json [--md OUT.md] [--png OUT.png]

For each technique (a curve: one setting varied), the table lists each setting's median frame
time and its errors, and marks the knee: the point farthest from the straight line between the
curve's first and last settings (log time against error, both normalised), past which more
time buys little accuracy.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from pathlib import Path

# the metric each panel plots, and whether larger is better
PANELS = [("shadow", "mae_area", "shadows: mean |error| vs an area light", False),
          ("shadow", "mismatch_point", "shadows: mismatch vs a point light's rays", False),
          ("motion", "psnr_db", "motion blur: PSNR vs sub-frame mean (dB)", True),
          ("lighting", "mean_8bit", "lighting: mean 8-bit error vs the equation", False)]
DEFAULTS = {"shadow filter": "pcf:4", "shadow map size": "1024", "motion blur: velocity": "16",
            "motion blur: camera": "16", "lighting: phong": "48"}


def load(path: Path):
    data = json.loads(path.read_text())
    curves = defaultdict(list)
    peers = []
    for b in data["benchmarks"]:
        info = b.get("extra_info", {})
        ms = b["stats"]["median"] * 1e3
        if "technique" in info:
            curves[info["technique"]].append((info["setting"], ms, info["error"]))
        elif "peer" in info:
            peers.append((b["name"], info, ms))
    for pts in curves.values():  # in the setting's order (numbers, then filter taps)
        pts.sort(key=_order)
    return data, curves, peers


def _order(point):
    tail = point[0].split(":")[-1]
    try:
        return (0, float(tail), point[0])
    except ValueError:
        return (-1, 0.0, point[0])  # "hard": no taps


def knee(points, metric, larger_better) -> int | None:
    """Index of the knee of (ms, error) points in the setting's order (Kneedle: farthest
    from the chord between the first and last points, in normalised log-time / error)."""
    if len(points) < 3:
        return None
    xs = [math.log(p[1]) for p in points]
    ys = [p[2][metric] for p in points]
    if larger_better:
        ys = [-y for y in ys]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    if x1 == x0 or y1 == y0:
        return None
    nx = [(x - x0) / (x1 - x0) for x in xs]
    ny = [(y - y0) / (y1 - y0) for y in ys]
    # the chord from the first point to the last; distance below it (error falls with time)
    ax, ay, bx, by = nx[0], ny[0], nx[-1], ny[-1]
    dist = [((bx - ax) * (ay - y) - (ax - x) * (by - ay)) for x, y in zip(nx, ny, strict=True)]
    i = max(range(len(points)), key=lambda k: dist[k])
    return i if dist[i] > 0 else None


def _fmt(v: float) -> str:
    return f"{v:.4f}" if abs(v) < 1 else f"{v:.2f}"


def table(data, curves, peers) -> str:
    m = data.get("machine_info", {})
    ocl = m.get("opencl", {})
    lines = [f"Device: {ocl.get('device', '?')} (driver {ocl.get('driver_version', '?')}); "
             f"{m.get('cpu', {}).get('brand_raw', m.get('processor', '?'))}, "
             f"{m.get('cpu_count', '?')} cores; clshade {m.get('versions', {}).get('clshade')}"
             f"{'; quick sweep' if m.get('quick') else ''}.", ""]
    for tech, pts in sorted(curves.items()):
        metrics = list(pts[0][2])
        panel = next((p for p in PANELS if tech.startswith(p[0]) and p[1] in metrics), None)
        k = knee(pts, panel[1], panel[3]) if panel else None
        default = next((v for key, v in DEFAULTS.items() if tech.startswith(key)), None)
        lines += [f"**{tech}**", "",
                  "| setting | ms (median) | " + " | ".join(metrics) + " | |",
                  "|---|---|" + "---|" * len(metrics) + "---|"]
        for i, (setting, ms, err) in enumerate(pts):
            notes = []
            if i == k:
                notes.append("knee")
            if setting == default:
                notes.append("default")
            lines.append(f"| {setting} | {ms:.2f} | " + " | ".join(_fmt(err[x]) for x in metrics)
                         + f" | {', '.join(notes)} |")
        lines.append("")
    if peers:
        lines += ["**peers, the same scene (demo.toml, spot light shadowed)**", "",
                  "| row | ms (median) | |", "|---|---|---|"]
        for name, info, ms in peers:
            what = info.get("gl_renderer", info.get("shadows", ""))
            lines.append(f"| {name} | {ms:.2f} | {info['peer']}: {what} |")
        lines.append("")
    return "\n".join(lines)


COLOURS = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207)]


def picture(curves, out: Path, panel_w=460, panel_h=300) -> None:
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.load_default()
    img = Image.new("RGB", (2 * panel_w, 2 * panel_h), "white")
    d = ImageDraw.Draw(img)
    for n, (prefix, metric, title, larger_better) in enumerate(PANELS):
        ox, oy = (n % 2) * panel_w, (n // 2) * panel_h
        left, top, right, bottom = ox + 56, oy + 24, ox + panel_w - 150, oy + panel_h - 36
        series = {t: p for t, p in sorted(curves.items())
                  if t.startswith(prefix) and metric in p[0][2]}
        d.text((ox + 8, oy + 6), title, fill="black", font=font)
        if not series:
            continue
        pts = [(ms, e[metric]) for p in series.values() for _, ms, e in p]
        x0, x1 = math.log10(min(p[0] for p in pts)), math.log10(max(p[0] for p in pts))
        y0, y1 = min(p[1] for p in pts), max(p[1] for p in pts)
        x1, y1 = (x1 if x1 > x0 else x0 + 1), (y1 if y1 > y0 else y0 + 1)
        y0, y1 = y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0)

        def at(ms, e, x0=x0, x1=x1, y0=y0, y1=y1, left=left, right=right, top=top,
               bottom=bottom):
            return (left + (math.log10(ms) - x0) / (x1 - x0) * (right - left),
                    bottom - (e - y0) / (y1 - y0) * (bottom - top))

        d.rectangle([left, top, right, bottom], outline=(120, 120, 120))
        for k in range(5):  # axis labels
            e = y0 + (y1 - y0) * k / 4
            d.text((ox + 4, at(1, e)[1] - 5), _fmt(e), fill=(80, 80, 80), font=font)
            ms = 10 ** (x0 + (x1 - x0) * k / 4)
            d.text((at(ms, y0)[0] - 12, bottom + 4), f"{ms:.3g}", fill=(80, 80, 80), font=font)
        d.text((left + 60, bottom + 18), "ms per frame (log)", fill=(80, 80, 80), font=font)
        for c, (tech, p) in enumerate(series.items()):
            col = COLOURS[c % len(COLOURS)]
            xy = [at(ms, e[metric]) for _, ms, e in p]
            if len(xy) > 1:
                d.line(xy, fill=col, width=2)
            for (x, y), (setting, _, _) in zip(xy, p, strict=True):
                d.ellipse([x - 3, y - 3, x + 3, y + 3], fill=col)
                d.text((x + 4, y - 11), setting.split(":")[-1], fill=col, font=font)
            k = knee(p, metric, larger_better)
            if k is not None:
                x, y = xy[k]
                d.ellipse([x - 7, y - 7, x + 7, y + 7], outline=col, width=2)
            d.text((right + 8, top + 14 * c), tech.split(": ", 1)[-1][:24], fill=col, font=font)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--md", type=Path, help="write the table here (default: print it)")
    ap.add_argument("--png", type=Path, help="write the accuracy-versus-time picture here")
    a = ap.parse_args(argv)
    data, curves, peers = load(a.results)
    text = table(data, curves, peers)
    if a.md:
        a.md.write_text(text + "\n")
    else:
        print(text)
    if a.png:
        picture(curves, a.png)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
