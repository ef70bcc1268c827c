"""The benchmarks do not rot: `clshade bench --quick` runs the reduced sweep (every bench file,
each point briefly) and writes the accuracy table and picture."""

import subprocess
import sys
from pathlib import Path

from PIL import Image

from clshade.cli import main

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
    assert "knee" in table
    img = Image.open(out / "accuracy.png")
    assert img.size[0] > 600 and len(set(img.convert("L").getdata())) > 10


def test_bench_options_are_checked(tmp_path, capsys):
    assert main(["bench", "--json", str(tmp_path / "no" / "such.json")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and len(err.strip().splitlines()) == 1
