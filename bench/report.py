"""Benchmark results into tables, pictures and the documentation's pages.

    python bench/report.py RESULTS.json [--md OUT.md] [--png OUT.png]   # one run
    python bench/report.py --docs [--check]        # every page from bench/results/*.json

A results file is pytest-benchmark's JSON of one run: one device, one code version.  Each
page and table says which (commit, date, device, driver, command), and every number in
docs/benchmarks.md, docs/results/ and the README's Benchmarks section is written here from
those files; ``--check`` fails when a page and the results disagree (tests/test_bench_docs.py).

For each technique (a curve: one setting varied) the accuracy table lists each setting's
median frame time and its errors, and marks the knee: the point farthest from the straight
line between the curve's first and last settings (log time against error, both normalised),
past which more time buys little accuracy.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "bench" / "results"

# the metric each panel plots, and whether larger is better
PANELS = [("shadow", "mae_area", "shadows: mean |error| vs an area light", False),
          ("shadow", "mismatch_point", "shadows: mismatch vs a point light's rays", False),
          ("motion", "psnr_db", "motion blur: PSNR vs the sub-frame mean (dB)", True),
          ("lighting", "mean_8bit", "lighting: mean 8-bit error vs the equation", False),
          ("texture", "rmse", "texture filter: RMS error vs the texture integrated over "
           "each pixel", False)]
DEFAULTS = {"shadow filter": "pcf:4", "shadow map size": "1024", "motion blur: velocity": "16",
            "motion blur: camera": "16", "lighting: phong": "48", "texture filter": "trilinear"}
#: settings without a number, in the order of their cost
NAMED_ORDER = {"hard": 0, "nearest": 0, "bilinear": 1, "trilinear": 2}
#: the accuracy pictures in docs/images and the results they are drawn from
PICTURES = {"accuracy-vs-time-cpu.png": "cpu-pocl-2core.json",
            "accuracy-vs-time-gpu.png": "gpu-h200.json",
            "texture-filter-vs-time-cpu.png": "cpu-pocl-2core-textures.json"}


# ------------------------------------------------------------------ reading a run

def load(path: Path):
    data = json.loads(Path(path).read_text())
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
    except ValueError:  # "hard", "trilinear": no taps
        return (-1, float(NAMED_ORDER.get(point[0], 0)), point[0])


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


def _panel(tech: str, metrics) -> tuple | None:
    return next((p for p in PANELS if tech.startswith(p[0]) and p[1] in metrics), None)


def _fmt(v: float) -> str:
    return f"{v:.4f}" if abs(v) < 1 else f"{v:.2f}"


def _ms(v: float) -> str:
    return f"{v:.2f}" if v < 10 else f"{v:.1f}" if v < 100 else f"{v:.0f}"


# ------------------------------------------------------------------ provenance

def device_name(data) -> str:
    m = data.get("machine_info", {})
    platform, _, dev = m.get("opencl", {}).get("device", "?").partition(" | ")
    if platform == "Portable Computing Language":  # PoCL's CPU device: say which CPU
        cpu = m.get("cpu", {}).get("brand_raw", "a CPU")
        return f"PoCL on {cpu}, {m.get('cpu_count', '?')} cores"
    return dev or platform


def provenance(data, name: str) -> list[str]:
    """Where a run's numbers come from: a two-column Markdown table."""
    m = data.get("machine_info", {})
    ocl, commit = m.get("opencl", {}), data.get("commit_info", {})
    cid = commit.get("id", "unknown")
    code = f"`{cid[:10]}`" + (" with uncommitted changes" if commit.get("dirty") else "")
    cpu = m.get("cpu", {}).get("brand_raw", m.get("processor", "?"))
    rows = [("results", f"`bench/results/{name}`"), ("commit", code),
            ("date", data.get("datetime", "?")[:16].replace("T", " ") + " UTC"),
            ("device", ocl.get("device", "?")),
            ("driver", f"{ocl.get('driver_version', '?')} ({ocl.get('platform_version', '?')})"),
            ("host", f"{cpu}, {m.get('cpu_count', '?')} cores"
                     + ("; quick sweep" if m.get("quick") else "")),
            ("command", f"`{data.get('command', '?')}`")]
    return ["| | |", "|---|---|"] + [f"| {k} | {v} |" for k, v in rows]


# ------------------------------------------------------------------ tables

def curve_tables(curves) -> list[str]:
    lines = []
    for tech, pts in sorted(curves.items()):
        metrics = list(pts[0][2])
        panel = _panel(tech, metrics)
        k = knee(pts, panel[1], panel[3]) if panel else None
        default = next((v for key, v in DEFAULTS.items() if tech.startswith(key)), None)
        lines += [f"**{tech}**", "",
                  "| setting | ms (median) | " + " | ".join(metrics) + " | |",
                  "|---|---|" + "---|" * len(metrics) + "---|"]
        for i, (setting, ms, err) in enumerate(pts):
            notes = (["knee"] if i == k else []) + (["default"] if setting == default else [])
            lines.append(f"| {setting} | {ms:.2f} | " + " | ".join(_fmt(err[x]) for x in metrics)
                         + f" | {', '.join(notes)} |")
        lines.append("")
    return lines


def table(data, curves, peers) -> str:
    """The accuracy-against-time tables of one run (and its peers' rows)."""
    lines = curve_tables(curves)
    if peers:
        lines += ["**peers: another renderer on the same scene, in the same run**", "",
                  "| row | ms (median) | |", "|---|---|---|"]
        for name, info, ms in peers:
            what = info.get("gl_renderer", info.get("shadows", ""))
            lines.append(f"| {name} | {ms:.2f} | {info['peer']}: {what} |")
        lines.append("")
    return "\n".join(lines)


def all_rows(data) -> list[str]:
    """Every row of a run, by benchmark file: median, minimum, IQR and rounds."""
    by_file = defaultdict(list)
    for b in data["benchmarks"]:
        by_file[b["fullname"].split("::")[0]].append(b)
    lines = []
    for f in sorted(by_file):
        lines += [f"**{f}**", "", "| row | median ms | min ms | IQR ms | rounds |",
                  "|---|---|---|---|---|"]
        for b in by_file[f]:
            s = b["stats"]
            lines.append(f"| {b['name']} | {_ms(s['median'] * 1e3)} | {_ms(s['min'] * 1e3)} | "
                         f"{_ms(s['iqr'] * 1e3)} | {s['rounds']} |")
        lines.append("")
    return lines


def page(path: Path) -> str:
    """The page of one run: where it comes from, its curves with their knees, every row."""
    data, curves, _ = load(path)
    lines = [f"# Benchmark run: {device_name(data)}", "",
             f"Generated by `python bench/report.py --docs` from `bench/results/{path.name}`.",
             "Times are medians of whole frames (the 8-bit image read back to numpy) unless a",
             "column says otherwise; compare rows of this run only.", ""]
    lines += provenance(data, path.name) + [""]
    if curves:
        lines += ["## Accuracy against time", ""] + curve_tables(curves)
    sweep = sweep_table(data)
    if sweep:
        lines += ["## Triangle-count sweep", ""] + sweep
    seq = sequence_table(data)
    if seq:
        lines += ["## Sequences end to end", ""] + seq
    lines += ["## Every row", ""] + all_rows(data)
    return "\n".join(lines).rstrip() + "\n"


# ------------------------------------------------------------------ the triangle sweep

def _save(fig, out: Path, title: str) -> None:
    """A picture's title, layout and file (no software tag: the same bytes run to run)."""
    import matplotlib.pyplot as plt

    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, metadata={"Software": None})
    plt.close(fig)


def sweep_rows(data, stages: bool = False) -> dict:
    """{(size, shadow): {triangles: {path: median ms}}} of a run's sweep rows (``stages``:
    the rows' stage times, {path: {stage: ms}}, instead)."""
    out: dict = defaultdict(lambda: defaultdict(dict))
    for b in data["benchmarks"]:
        sw = b.get("extra_info", {}).get("sweep")
        if sw:
            out[(sw["size"], sw["shadow"])][sw["triangles"]][sw["path"]] = (
                b["extra_info"].get("stages_ms", {}) if stages else b["stats"]["median"] * 1e3)
    return out


def _tris(n: int) -> str:
    return f"{n / 1e6:.2f} M" if n >= 10**6 else f"{n / 1e3:.0f} k"


#: the stages of the view's raster pass (its device time: the triangles a second it keeps up)
VIEW_STAGES = ("setup", "bin", "raster")


def _view_ms(stages: dict) -> float:
    """The view's raster pass of a row's stage times (ms; 0 where it has none)."""
    return sum(stages.get(k, 0.0) for k in VIEW_STAGES)


def sweep_table(data) -> list[str]:
    """Per size and shadow: each triangle count's frame time on each path and pyrender's,
    the triangles a second of the faster clshade path and pyrender's time over it, and of
    that path the view's raster pass alone (setup, bin and raster: device time) and the
    shadow pass."""
    rows, stage_rows = sweep_rows(data), sweep_rows(data, stages=True)
    lines = []
    for (size, shadow), by_count in sorted(rows.items()):
        paths = sorted({p for d in by_count.values() for p in d if p != "pyrender"})
        peer = any("pyrender" in d for d in by_count.values())
        head = ["triangles"] + [f"{p} ms" for p in paths] + (["pyrender ms"] if peer else []) \
            + ["M triangles/s (faster path)"] + (["pyrender / clshade"] if peer else []) \
            + ["view pass M triangles/s"] + (["shadow pass ms"] if shadow == "spot" else []) \
            + ["slowest stage (faster path)"]
        light = "one shadowed spot" if shadow == "spot" else "no shadows"
        lines += [f"**{size.replace('x', '×')}, {light}**",
                  "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for n, d in sorted(by_count.items()):
            best = min((d[p] for p in paths if p in d), default=None)
            cells = [_tris(n)] + [_ms(d[p]) if p in d else "" for p in paths]
            if peer:
                cells.append(_ms(d["pyrender"]) if "pyrender" in d else "")
            cells.append(f"{n / best / 1e3:.1f}" if best else "")
            if peer:
                cells.append(f"**{d['pyrender'] / best:.1f}×**" if best and "pyrender" in d
                             else "")
            fast = min((p for p in paths if p in d), key=d.get, default=None)
            st = stage_rows[(size, shadow)][n].get(fast) or {}
            view = _view_ms(st)
            cells.append(f"{n / view / 1e3:.0f}" if view else "")
            if shadow == "spot":
                cells.append(_ms(st["shadow[0]"]) if "shadow[0]" in st else "")
            top = max(st, key=st.get, default=None)
            cells.append(f"{top} {_ms(st[top])} ms" if top else "")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def sequence_rows(data) -> list[dict]:
    """A run's sequence rows (bench/test_sequence.py): kind, frames a second, the split."""
    out = []
    for b in data["benchmarks"]:
        sq = b.get("extra_info", {}).get("sequence")
        if sq:
            out.append({**sq, "split": b["extra_info"].get("split_ms", {})})
    return out


def sequence_table(data) -> list[str]:
    """Each way of running a sequence: frames a second end to end, against rendering alone,
    and the median frame's render, read-back, encode and write times."""
    rows = sequence_rows(data)
    if not rows:
        return []
    alone = next((r["frames_per_s"] for r in rows if r["kind"] == "render only"), None)
    head = ["sequence", "size", "frames", "frames/s", "of render-only", "render ms",
            "read-back ms", "encode ms", "write ms"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        sp = r["split"]
        cells = [r["kind"], r["size"].replace("x", "×"), str(r["frames"]),
                 f"{r['frames_per_s']:.1f}",
                 f"{r['frames_per_s'] / alone:.2f}" if alone else ""]
        cells += [_ms(sp[k]) if k in sp else "" for k in
                  ("render_ms", "readback_ms", "encode_ms", "write_ms")]
        lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


def sweep_picture(data, out: Path, title: str = "") -> None:
    """Frame time against triangles on log-log axes: a line per path (and pyrender) and per
    shadow setting, a panel per image size."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = sweep_rows(data)
    sizes = sorted({k[0] for k in rows}, key=lambda s: int(s.split("x")[0]))
    fig, axes = plt.subplots(1, len(sizes), figsize=(6.5 * len(sizes), 4.6), dpi=100,
                             squeeze=False)
    for ax, size in zip(axes[0], sizes, strict=True):
        for (sz, shadow), by_count in sorted(rows.items()):
            if sz != size:
                continue
            for path in sorted({p for d in by_count.values() for p in d}):
                pts = sorted((n, d[path]) for n, d in by_count.items() if path in d)
                style = "s--" if path == "pyrender" else "o-"
                ax.plot([n for n, _ in pts], [ms for _, ms in pts], style, ms=4, lw=1.4,
                        label=f"{path}, {'shadowed spot' if shadow == 'spot' else 'no shadows'}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("triangles (log)", fontsize=9)
        ax.set_ylabel("ms per frame (log)", fontsize=9)
        ax.set_title(size.replace("x", "×"), fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=7)
    _save(fig, out, title)


#: the sweep pictures in docs/images and the results they are drawn from (where kept)
SWEEP_PICTURES = {"sweep-cpu.png": "cpu-pocl-2core-sweep.json",
                  "sweep-gpu.png": "gpu-h200-sweep.json"}


# ------------------------------------------------------------------ headline numbers

def _rows(data) -> dict[str, dict]:
    return {b["fullname"].split("::")[-1]: b for b in data["benchmarks"]}


def _med(rows, name) -> float | None:
    b = rows.get(name)
    return b["stats"]["median"] * 1e3 if b else None


def headlines(data) -> list[tuple[str, str]]:
    """(what, value) pairs a run supports: clshade against pyrender on the same scene, and
    the full frame alone and queued ahead."""
    rows, out = _rows(data), []
    sizes = sorted({re.search(r"\[(\d+x\d+)\]", n).group(1) for n in rows
                    if n.startswith("test_pyrender_hard_shadows[")},
                   key=lambda s: int(s.split("x")[0]))
    for size in sizes:
        py = _med(rows, f"test_pyrender_hard_shadows[{size}]")
        hard = _med(rows, f"test_clshade_same_scene[hard-{size}]")
        pcf = _med(rows, f"test_clshade_same_scene[pcf:4-{size}]")
        if py and pcf:
            text = (f"pyrender (hard) {_ms(py)} ms; clshade PCF 4×4 {_ms(pcf)} ms: "
                    f"**{py / pcf:.1f}×**")
            if hard:
                text += f", hard {_ms(hard)} ms: {py / hard:.1f}×"
            out.append((f"demo scene, one shadowed spot, {size.replace('x', '×')}", text))
    alt = rows.get("test_alternating_with_pyrender[pcf:4]")
    if alt and "times" in alt.get("extra_info", {}):
        t = alt["extra_info"]["times"]
        py, cl = t["pyrender"]["median_ms"], t["clshade"]["median_ms"]
        out.append(("the same at 640×360, the two timed in turn, round by round",
                    f"pyrender {_ms(py)} ms; clshade PCF 4×4 {_ms(cl)} ms: **{py / cl:.1f}×**"))
    for (size, shadow), by_count in sorted(sweep_rows(data).items()):
        if shadow != "spot":
            continue
        for n, d in sorted(by_count.items())[-1:]:  # the sweep's largest count
            best = min((v for p, v in d.items() if p != "pyrender"), default=None)
            if best and "pyrender" in d:
                path = min((p for p in d if p != "pyrender"), key=d.get)
                out.append((f"{_tris(n)} triangles (64 tessellated spheres), one shadowed spot, "
                            f"{size.replace('x', '×')}",
                            f"pyrender {_ms(d['pyrender'])} ms; clshade ({path}) {_ms(best)} ms: "
                            f"**{d['pyrender'] / best:.1f}×**"))
    for b in data["benchmarks"]:
        e = b.get("extra_info", {})
        if "alternating" in e and "times" in e:
            alt, t = e["alternating"], e["times"]
            py, cl = t["pyrender"]["median_ms"], t["clshade"]["median_ms"]
            out.append((f"the same, {_tris(alt['triangles'])} triangles, "
                        f"{alt['size'].replace('x', '×')}, the two timed in turn, round by round",
                        f"pyrender {_ms(py)} ms; clshade {_ms(cl)} ms: **{py / cl:.1f}×**"))
        if "clip_test" in e and "times" in e:
            c, t = e["clip_test"], e["times"]
            on, off = t["clip test"]["median_ms"], t["every triangle counted"]["median_ms"]
            out.append((f"{_tris(c['triangles'])} triangles, {c['size'].replace('x', '×')}, "
                        "one shadowed spot: the host's clip test (the objects it cannot "
                        "prove unclipped counted alone) and every triangle counted, in turn",
                        f"clip test {_ms(on)} ms; every triangle counted {_ms(off)} ms: "
                        f"**{off - on:.1f} ms** saved"))
    for b in data["benchmarks"]:
        e = b.get("extra_info", {})
        if e.get("target") == "peak memory":
            out.append((f"{_tris(e['triangles'])} triangles (64 tessellated spheres), one "
                        f"shadowed spot, {e['size'].replace('x', '×')}, in a process of its own",
                        f"peak resident memory **{e['peak_rss_mib'] / 1024:.2f} GiB** (of "
                        f"{e['limit_mib'] / 1024:.0f} GiB); a frame {_ms(e['frame_ms'])} ms"))
    floors = {b["extra_info"]["floor"]["pass"]: b["extra_info"]["floor"]
              for b in data["benchmarks"] if "floor" in b.get("extra_info", {})}
    for name, copy, label, what, copying in (
            ("shade", "copy", "shade", lambda f: f"the shade pass ({f['of']}, the demo's two "
             "shadowed lights)", "copying the same buffers"),
            ("shadow", "shadow copy", "shadow pass", lambda f: "the depth-only shadow pass of "
             f"{_tris(f['triangles'])} triangles", "reading its triangles and writing the map")):
        if name in floors and copy in floors:
            sh, cp = floors[name], floors[copy]
            out.append((f"{what(sh)}, {sh['size'].replace('x', '×')}, against its memory floor "
                        f"(a kernel {copying})",
                        f"{label} {_ms(sh['pass_ms'])} ms; "
                        f"copy {_ms(cp['pass_ms'])} ms: "
                        f"**{sh['pass_ms'] / cp['pass_ms']:.0f}×** the floor"))
    for b in data["benchmarks"]:
        e = b.get("extra_info", {})
        if "shade_lanes" in e and "times" in e:
            sl, t = e["shade_lanes"], e["times"]
            one = t["a sample a work-item"]["median_ms"]
            lanes = t[f"{sl['lanes']} scalar lanes"]["median_ms"]
            cp = floors.get("copy")
            floor = (f"; {lanes / cp['pass_ms']:.0f}× the copy floor" if cp else "")
            out.append((f"the shade pass, {sl['of']}, {sl['size'].replace('x', '×')}: a sample "
                        f"a work-item and {sl['lanes']} scalar lanes (lighting_scalar.h), in turn",
                        f"a sample a work-item {_ms(one)} ms; lanes {_ms(lanes)} ms: "
                        f"**{one / lanes:.1f}×**{floor}"))
    for b in data["benchmarks"]:
        e = b.get("extra_info", {})
        cp = floors.get("copy")
        if "shade_parts" in e and "times" in e and cp:
            t = {k: v["median_ms"] for k, v in e["times"].items()}
            parts = "; ".join(f"{label} {_ms(t[k])} ms ({t[k] / cp['pass_ms']:.1f}×)"
                              for k, label in (("unshadowed", "the lights unshadowed"),
                                               ("hard", "both shadowed, hard"),
                                               ("pcf 4x4", "PCF 4×4")))
            out.append((f"the shade pass, the demo's lights, "
                        f"{e['shade_parts']['size'].replace('x', '×')}, in turn, each against "
                        "the copy floor: the equation, then the shadowed lights' receivers "
                        "(hard: one tap), then PCF 4×4's taps",
                        parts))
    plain = _med(rows, "test_texture_cost[untextured]")
    tex = _med(rows, "test_texture_cost[textured]")
    if plain and tex:
        size = rows["test_texture_cost[textured]"]["extra_info"].get("size", "?")
        out.append(("texturing, the demo's objects each with a base-colour map (trilinear), "
                    f"one shadowed spot, {size.replace('x', '×')}",
                    f"textured {_ms(tex)} ms; untextured {_ms(plain)} ms: **{tex / plain:.2f}×** "
                    "the time"))
    for b in data["benchmarks"]:
        e = b.get("extra_info", {})
        if "png_encoders" in e and "times" in e:
            t, n = e["times"], e["png_encoders"]["bytes"]
            isal, zl = t["isal level 1"]["median_ms"], t["zlib level 1"]["median_ms"]
            out.append((f"a {e['png_encoders']['size'].replace('x', '×')} frame as PNG, "
                        "the encoders timed in turn",
                        f"level 1 by ISA-L {_ms(isal)} ms ({n['isal level 1'] / 2**20:.1f} MiB), "
                        f"by zlib {_ms(zl)} ms ({n['zlib level 1'] / 2**20:.1f} MiB): "
                        f"**{zl / isal:.1f}×** faster; Pillow's level 6 "
                        f"{_ms(t['Pillow level 6']['median_ms'])} ms "
                        f"({n['Pillow level 6'] / 2**20:.1f} MiB)"))
    seq = {r["kind"]: r for r in sequence_rows(data)}
    if "render only" in seq:
        alone = seq["render only"]
        parts = [f"render only {alone['frames_per_s']:.1f} frames/s"]
        for kind, r in seq.items():
            if kind != "render only":
                parts.append(f"{kind} {r['frames_per_s']:.1f} "
                             f"(**{r['frames_per_s'] / alone['frames_per_s']:.2f}×**)")
        out.append((f"a sequence of the full frame, {alone['size'].replace('x', '×')}, "
                    "rendered and written", "; ".join(parts)))
    for size in ("3840x2160",):
        alone = _med(rows, f"test_full_frame[{size}-host_array]")
        queued = _med(rows, f"test_full_frame_pipelined[{size}]")
        if alone or queued:
            parts = ([f"{_ms(alone)} ms alone (into `host_array()`)"] if alone else []) + \
                    ([f"**{_ms(queued)} ms** a frame with the next queued ahead"]
                     if queued else [])
            out.append((f"full frame (8 lights, two shadowed with PCF 8×8, 16-sample blur), "
                        f"{size.replace('x', '×')}", "; ".join(parts)))
        big = rows.get(f"test_full_frame_1m[{size}-host_array]")
        if big:
            st = big.get("extra_info", {}).get("stages_ms", {})
            new = _med(rows, f"test_full_frame_1m[{size}-new]")
            text = f"**{_ms(big['stats']['median'] * 1e3)} ms** alone (into `host_array()`)"
            if new:
                text += f", {_ms(new)} ms into a new array"
            if st:
                text += f"; its kernels {_ms(sum(st.values()))} ms of device time"
            untimed = _med(rows, f"test_full_frame_1m[{size}-untimed]")
            if untimed:
                text += f"; **{_ms(untimed)} ms** with pass times off (`pass_times = False`)"
                host = rows[f"test_full_frame_1m[{size}-untimed]"].get(
                    "extra_info", {}).get("host_queue_ms")
                if host:
                    text += f", of which the host queues it in {_ms(host)} ms"
            tris = big["extra_info"].get("triangles")
            out.append((f"the full frame with {_tris(tris) if tris else '1 M'} triangles, "
                        f"{size.replace('x', '×')}", text))
    for (size, shadow), by_count in sorted(sweep_rows(data, stages=True).items()):
        if shadow != "spot":
            continue
        for n, paths in sorted(by_count.items()):
            st = paths.get("small16")
            if n < 900_000 or not st or "shadow[0]" not in st:  # the millions
                continue
            view = _view_ms(st)
            rate = n / view / 1e3 if view else 0.0  # M triangles a second
            rate_text = f"{rate / 1e3:.2f} G" if rate >= 1e3 else f"{rate:.1f} M"
            out.append((f"{_tris(n)} triangles, {size.replace('x', '×')}, small16: the view's "
                        "raster pass (setup, bin, raster) and the 2048² shadow pass, device "
                        "time", f"view **{_ms(view)} ms** ({rate_text} triangles/s); "
                        f"shadow pass **{_ms(st['shadow[0]'])} ms**"))
    return out


def _runs() -> list[tuple[Path, dict]]:
    return [(p, json.loads(p.read_text())) for p in sorted(RESULTS.glob("*.json"))]


def summary_block() -> str:
    """docs/benchmarks.md's results: per run its provenance and its headline numbers."""
    lines = []
    for path, data in _runs():
        m = data.get("machine_info", {}).get("opencl", {})
        commit = data.get("commit_info", {}).get("id", "unknown")[:10]
        lines += [f"### {device_name(data)}: `{path.name}`", "",
                  f"Commit `{commit}`, {data.get('datetime', '?')[:10]}, driver "
                  f"{m.get('driver_version', '?')}; `{data.get('command', '?')}`; "
                  f"[every row](results/{path.stem}.md).", ""]
        heads = headlines(data)
        if heads:
            lines += ["| | |", "|---|---|"] + [f"| {k} | {v} |" for k, v in heads] + [""]
    return "\n".join(lines).rstrip()


def readme_block() -> str:
    """The README's headline numbers: per device, each headline from the newest run that
    has it, with where that run comes from."""
    seen: dict[str, set] = {}
    chosen = []
    for path, data in sorted(_runs(), key=lambda pd: pd[1].get("datetime", ""), reverse=True):
        labels = seen.setdefault(device_name(data), set())
        fresh = [(k, v) for k, v in headlines(data) if k not in labels]
        if fresh:
            labels.update(k for k, _ in fresh)
            chosen.append((path, data, fresh))
    lines = []
    for path, data, heads in sorted(chosen, key=lambda c: c[0].name):
        m = data.get("machine_info", {}).get("opencl", {})
        commit = data.get("commit_info", {}).get("id", "unknown")[:10]
        lines += [f"**{device_name(data)}** (driver {m.get('driver_version', '?')}; commit "
                  f"`{commit}`, {data.get('datetime', '?')[:10]}; `{data.get('command', '?')}`; "
                  f"[the run](docs/results/{path.stem}.md)):", ""]
        lines += [f"- {k}: {v}" for k, v in heads] + [""]
    return "\n".join(lines).rstrip()


def results_block() -> str:
    """bench/README.md's list of the runs kept."""
    lines = ["| results | device | commit | date | page |", "|---|---|---|---|---|"]
    for path, data in _runs():
        commit = data.get("commit_info", {}).get("id", "unknown")[:10]
        lines.append(f"| `results/{path.name}` | {device_name(data)} | `{commit}` | "
                     f"{data.get('datetime', '?')[:10]} | "
                     f"[docs/results/{path.stem}.md](../docs/results/{path.stem}.md) |")
    return "\n".join(lines)


# ------------------------------------------------------------------ pictures

def picture(curves, out: Path, title: str = "") -> None:
    """Accuracy against time per frame: a panel per error metric, a curve per technique,
    each point labelled with its setting and each curve's knee circled."""
    import matplotlib
    import numpy as np

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, LogLocator

    panels = [p for p in PANELS if any(t.startswith(p[0]) for t in curves)]
    if len(panels) == 1:
        fig, ax = plt.subplots(1, 1, figsize=(7, 4.8), dpi=100)
        axes = np.array([ax])
    else:
        rows = -(-len(panels) // 2)
        fig, axes = plt.subplots(rows, 2, figsize=(12, 4.25 * rows), dpi=100)
    # (an odd number of panels leaves the last axes empty)
    for ax, (prefix, metric, name, larger_better) in zip(axes.flat, panels, strict=False):
        ax.set_title(name, fontsize=10)
        series = {t: p for t, p in sorted(curves.items())
                  if t.startswith(prefix) and metric in p[0][2]}
        for tech, pts in series.items():
            xs, ys = [ms for _, ms, _ in pts], [e[metric] for _, _, e in pts]
            line, = ax.plot(xs, ys, "o-", ms=4, lw=1.5, label=tech.split(": ", 1)[-1])
            for (setting, x, _), y in zip(pts, ys, strict=True):
                ax.annotate(setting.split(":")[-1], (x, y), textcoords="offset points",
                            xytext=(4, 4), fontsize=7, color=line.get_color())
            k = knee(pts, metric, larger_better)
            if k is not None:
                ax.plot([xs[k]], [ys[k]], "o", ms=12, mfc="none", mec=line.get_color(), mew=1.5)
                ax.annotate("knee", (xs[k], ys[k]), textcoords="offset points",
                            xytext=(-10, -16), fontsize=7, color=line.get_color())
        ax.set_xscale("log")
        spans = [ms for p in series.values() for _, ms, _ in p]
        narrow = bool(spans) and max(spans) / min(spans) < 10  # under a decade: more ticks
        subs = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 7.0) if narrow else (1.0, 2.0, 5.0)
        ax.xaxis.set_major_locator(LogLocator(base=10, subs=subs))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(FuncFormatter(lambda v, _: ""))
        ax.set_xlabel("ms per frame (log)", fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(True, which="major", alpha=0.3)
        if series:
            ax.legend(fontsize=7, loc="best", framealpha=0.85)
    _save(fig, out, title)


# ------------------------------------------------------------------ the documentation

def long_block() -> str:
    """docs/robustness.md's long runs: the fuzzing and memory runs in bench/results/long/."""
    lines = []
    for path in sorted((RESULTS / "long").glob("*.json")):
        d = json.loads(path.read_text())
        when = f"commit `{d['commit'][:10]}`, {d['datetime'][:10]}; `{d['command']}`"
        if "growth_kib_per_1000_frames" in d:
            warm = next(f for f, _ in d["samples"] if f >= min(1000, d["frames"] // 10))
            lines.append(f"- {d['frames']} frames of `{d['scene']}` at {d['size']} on "
                         f"{d.get('device', 'the CPU device')} in {d['wall_s']:.0f} s: resident "
                         f"memory {d['rss_kib_after_warmup'] / 1024:.1f} MiB after {warm} "
                         f"frames, {d['rss_kib_at_end'] / 1024:.1f} MiB at the end: "
                         f"**{d['growth_kib_per_1000_frames']:.0f} KiB per 1000 frames** "
                         f"({when}; `bench/results/long/{path.name}`)")
        elif "examples_per_test" in d:
            verdict = "every one clean" if d["passed"] else "**failures**"
            lines.append(f"- fuzzing: {d['examples_per_test']} examples of each of "
                         f"{len(d['tests'])} tests in {d['wall_s']:.0f} s, {verdict} "
                         f"({when}; `bench/results/long/{path.name}`)")
    return "\n".join(lines) or "(no long runs kept)"


def _run_for_docs(results: str):
    """A kept run for a page's generated table: (its curves, its data, the line saying which
    device, driver, commit, date and command the table comes from)."""
    path = RESULTS / results
    _, curves, _ = load(path)
    data = json.loads(path.read_text())
    m = data.get("machine_info", {}).get("opencl", {})
    commit = data.get("commit_info", {}).get("id", "unknown")[:10]
    line = (f"{device_name(data)}, driver {m.get('driver_version', '?')}, commit `{commit}`, "
            f"{data.get('datetime', '?')[:10]}; `{data.get('command', '?')}` "
            f"([the run](results/{path.stem}.md)):")
    return curves, data, line


SHADOW_FILTERS = [("hard", "hard", ["hard"]),
                  ("pcf", "PCF 2×2 / 4×4 / 8×8", ["pcf:2", "pcf:4", "pcf:8"]),
                  ("bilinear", "bilinear 2 / 4", ["bilinear:2", "bilinear:4"]),
                  ("disk", "disk 16 / 32", ["disk:16", "disk:32"]),
                  ("pcss", "PCSS 16 / 32 / 64", ["pcss:16", "pcss:32", "pcss:64"])]


def shadow_block(results: str = "cpu-pocl-2core.json") -> str:
    """docs/shadows.md's filter and map-size tables: the CPU run's shadow curves."""
    curves, data, provenance_line = _run_for_docs(results)

    def cells(tech, settings, key, fmt):
        pts = {setting: (ms, err) for setting, ms, err in curves.get(tech, [])}
        return " / ".join(fmt(pts[x][0] if key is None else pts[x][1][key]) if x in pts
                          else "–" for x in settings)

    lines = [provenance_line, "",
             "| filter | ms | mismatch vs a point light | mean \\|error\\| vs an area light "
             "(256 rays) |", "|---|---|---|---|"]
    for tech, label, settings in SHADOW_FILTERS:
        t = f"shadow filter: {tech}"
        lines.append(f"| {label} | {cells(t, settings, None, lambda v: f'{v:.1f}')} | "
                     f"{cells(t, settings, 'mismatch_point', lambda v: f'{100 * v:.2f}')} % | "
                     f"{cells(t, settings, 'mae_area', lambda v: f'{v:.3f}')} |")
    sizes = ["128", "256", "512", "1024", "2048", "4096"]
    pts = {setting: (ms, err) for setting, ms, err in curves.get("shadow map size, hard", [])}
    lines += ["", "| map size (hard) | " + " | ".join(sizes) + " |",
              "|---|" + "---|" * len(sizes),
              "| mismatch vs a point light | " + " | ".join(
                  f"{100 * pts[x][1]['mismatch_point']:.2f} %" if x in pts else "–"
                  for x in sizes) + " |",
              "| ms | " + " | ".join(f"{pts[x][0]:.1f}" if x in pts else "–" for x in sizes)
              + " |"]
    return "\n".join(lines)


def phong_block(results: str = "cpu-pocl-2core.json") -> str:
    """docs/phong.md's tessellation table and the cost of lights: the CPU run's rows."""
    curves, data, provenance_line = _run_for_docs(results)
    phong = {st: (ms, e) for st, ms, e in curves.get("lighting: phong", [])}
    gouraud = {st: (ms, e) for st, ms, e in curves.get("lighting: gouraud", [])}
    lines = [provenance_line, "",
             "| sphere segments | Phong: mean / max 8-bit error | Gouraud: mean / max | "
             "Phong ms | Gouraud ms |", "|---|---|---|---|---|"]
    for st in sorted(set(phong) & set(gouraud), key=int):
        (pm, pe), (gm, ge) = phong[st], gouraud[st]
        lines.append(f"| {st} | {_fmt(pe['mean_8bit'])} / {_fmt(pe['max_8bit'])} | "
                     f"{_fmt(ge['mean_8bit'])} / {_fmt(ge['max_8bit'])} | {pm:.1f} | {gm:.1f} |")
    lights = sorted((b["extra_info"]["lights"], b["stats"]["median"] * 1e3)
                    for b in data["benchmarks"] if b["name"].startswith("test_frame_lights["))
    if len(lights) >= 2:
        (n0, t0), (n1, t1) = lights[0], lights[-1]
        lines += ["", "The demo scene at 640×360 without shadows: "
                  + ", ".join(f"{t:.1f} ms with {n} light{'s' if n > 1 else ''}"
                              for n, t in lights)
                  + f": about **{(t1 - t0) / (n1 - n0):.2f} ms a light**."]
    return "\n".join(lines)


def motion_block(results: str = "cpu-pocl-2core.json") -> str:
    """docs/motion-blur.md's table: PSNR and time per sample count, from the CPU run."""
    curves, data, provenance_line = _run_for_docs(results)

    def pts(tech):
        return {st: (ms, e["psnr_db"]) for st, ms, e in curves.get(f"motion blur: {tech}", [])}

    vel, cam, sub, none = pts("velocity"), pts("camera"), pts("sub-frames"), pts("none")
    counts = sorted(set(vel) | set(cam), key=int)
    def row(label, d, i):  # i: 0 the time, 1 the PSNR
        return f"| {label} | " + " | ".join(f"{d[c][i]:.1f}" if c in d else "–"
                                            for c in counts) + " |"

    lines = [provenance_line, "",
             "| samples | " + " | ".join(counts) + " |", "|---|" + "---|" * len(counts),
             row("velocity method, dB", vel, 1), row("velocity method, ms", vel, 0),
             row("the thesis's method, dB", cam, 1), row("the thesis's method, ms", cam, 0),
             row("N sub-frames (the reference), dB", sub, 1), row("N sub-frames, ms", sub, 0)]
    if none:
        ms, db = next(iter(none.values()))
        lines += ["", f"No blur: {db:.1f} dB, {ms:.1f} ms."]
    return "\n".join(lines)


BLOCKS = {  # file: (marker, generator)
    ROOT / "docs" / "benchmarks.md": ("results", summary_block),
    ROOT / "README.md": ("benchmark-headlines", readme_block),
    ROOT / "bench" / "README.md": ("results-kept", results_block),
    ROOT / "docs" / "robustness.md": ("long-runs", long_block),
    ROOT / "docs" / "shadows.md": ("shadow-tables", shadow_block),
    ROOT / "docs" / "phong.md": ("phong-tables", phong_block),
    ROOT / "docs" / "motion-blur.md": ("motion-table", motion_block),
}


def _replace_block(text: str, marker: str, body: str, where: Path) -> str:
    start, end = f"<!-- {marker}: generated by bench/report.py -->", f"<!-- end {marker} -->"
    i, j = text.find(start), text.find(end)
    if i < 0 or j < i:
        raise SystemExit(f"{where}: no '{start}' ... '{end}' block")
    return text[: i + len(start)] + "\n" + body + "\n" + text[j:]


def documents() -> dict[Path, str]:
    """Every generated page and block: path -> the text it should have."""
    out = {ROOT / "docs" / "results" / f"{p.stem}.md": page(p)
           for p in sorted(RESULTS.glob("*.json"))}
    for path, (marker, make) in BLOCKS.items():
        out[path] = _replace_block(path.read_text(), marker, make(), path)
    return out


def docs(check: bool = False) -> list[Path]:
    """Write the pages (or, with ``check``, list those that differ from the results)."""
    stale = []
    wanted = documents()
    folder = ROOT / "docs" / "results"
    extra = [p for p in folder.glob("*.md") if p not in wanted] if folder.is_dir() else []
    for path, text in wanted.items():
        if not path.is_file() or path.read_text() != text:
            stale.append(path)
            if not check:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text)
    stale += extra
    if not check:
        for p in extra:
            p.unlink()
        for image, results in PICTURES.items():
            _, curves, _ = load(RESULTS / results)
            data = json.loads((RESULTS / results).read_text())
            picture(curves, ROOT / "docs" / "images" / image,
                    f"{device_name(data)}: bench/results/{results}")
        for image, results in SWEEP_PICTURES.items():
            if (RESULTS / results).is_file():
                data = json.loads((RESULTS / results).read_text())
                sweep_picture(data, ROOT / "docs" / "images" / image,
                              f"{device_name(data)}: bench/results/{results}")
    return stale


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path, nargs="?")
    ap.add_argument("--md", type=Path, help="write the table here (default: print it)")
    ap.add_argument("--png", type=Path, help="write the accuracy-versus-time picture here")
    ap.add_argument("--docs", action="store_true", help="regenerate the documentation's pages")
    ap.add_argument("--check", action="store_true", help="with --docs: fail if any is stale")
    a = ap.parse_args(argv)
    if a.docs:
        stale = docs(check=a.check)
        for p in stale:
            print(f"{'stale' if a.check else 'wrote'}: {p.relative_to(ROOT)}", file=sys.stderr)
        return 1 if a.check and stale else 0
    if a.results is None:
        ap.error("give a results file, or --docs")
    data, curves, peers = load(a.results)
    text = table(data, curves, peers)
    if a.md:
        a.md.write_text(text + "\n")
    else:
        print(text)
    if a.png:
        picture(curves, a.png, f"{device_name(data)}: {a.results.name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
