"""The benchmarks do not rot: `clshade bench --quick` runs the reduced sweep (every bench file,
each point briefly) and writes the accuracy table and picture."""

import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from clshade.apps.cli import main

ROOT = Path(__file__).resolve().parent.parent


def test_quick_benchmarks_run_and_report(tmp_path):
    out = tmp_path / "report"
    p = subprocess.run([sys.executable, "-m", "clshade", "bench", "--quick", "--json",
                        str(tmp_path / "quick.json"), "--report", str(out)],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    table = (out / "accuracy.md").read_text()
    for technique in ("shadow filter: pcf", "shadow map size, hard", "motion blur: velocity",
                      "motion blur: sub-frames", "lighting: phong"):
        assert f"**{technique}**" in table, technique
    img = Image.open(out / "accuracy.png")
    assert img.size[0] > 600 and len(np.unique(np.asarray(img.convert("L")))) > 10


def test_bench_options_are_checked(tmp_path, capsys):
    assert main(["bench", "--json", str(tmp_path / "no" / "such.json")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and len(err.strip().splitlines()) == 1


def test_knee_is_where_more_time_stops_buying_accuracy():
    import importlib.util

    spec = importlib.util.spec_from_file_location("report", ROOT / "bench" / "report.py")
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    # error falls by a quarter per doubling of time up to 8, then barely moves
    pts = [(str(n), float(n), {"e": e}) for n, e in
           ((1, 1.0), (2, 0.75), (4, 0.5), (8, 0.25), (16, 0.24), (32, 0.23), (64, 0.22))]
    assert pts[report.knee(pts, "e", False)][0] == "8"
    psnr = [(p[0], p[1], {"db": -10 * p[2]["e"]}) for p in pts]  # larger is better
    assert psnr[report.knee(psnr, "db", True)][0] == "8"
    assert report.knee(pts[:2], "e", False) is None
