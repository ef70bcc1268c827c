"""The benchmark pages say what the results say: docs/results/, docs/benchmarks.md's tables,
the README's headline numbers and bench/README.md's list are generated from
bench/results/*.json by bench/report.py, and a page that disagrees with its results fails."""

import importlib.util
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _report():
    spec = importlib.util.spec_from_file_location("report", ROOT / "bench" / "report.py")
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    return report


def test_pages_are_generated_from_the_results():
    stale = _report().docs(check=True)
    assert not stale, f"python bench/report.py --docs: stale {[str(p) for p in stale]}"


def test_each_run_has_a_page_naming_its_commit_device_date_and_command():
    report = _report()
    for path in sorted((ROOT / "bench" / "results").glob("*.json")):
        data = json.loads(path.read_text())
        text = report.page(path)
        assert data["commit_info"]["id"][:10] in text
        assert data["machine_info"]["opencl"]["device"] in text
        assert data["datetime"][:10] in text and data["command"] in text


def test_a_changed_result_makes_its_page_stale(tmp_path, monkeypatch):
    report = _report()
    src = ROOT / "bench" / "results" / "gpu-h100-targets.json"
    data = json.loads(src.read_text())
    doubled = None
    for b in data["benchmarks"]:
        if b["name"] == "test_full_frame_pipelined[3840x2160]":
            b["stats"]["median"] *= 2
            doubled = b["stats"]["median"] * 1e3
    (tmp_path / src.name).write_text(json.dumps(data))
    monkeypatch.setattr(report, "RESULTS", tmp_path)
    lines = [ln for ln in report.readme_block().splitlines() if "queued ahead" in ln]
    m = lines and re.search(r"\*\*([\d.]+) ms\*\* a frame", lines[0])
    assert doubled and m and abs(float(m.group(1)) / doubled - 1) < 0.01, lines


def test_the_docs_tell_no_history():
    """Product docs describe clshade as it is; what changed when is CHANGELOG.md's."""
    pages = [ROOT / "README.md", ROOT / "bench" / "README.md", *(ROOT / "docs").rglob("*.md")]
    words = re.compile(r"\b(this|last|previous|earlier|the) session\b|\bsessions? ago\b",
                       re.I)
    bad = [f"{p.relative_to(ROOT)}: {m.group(0)}" for p in pages
           for m in words.finditer(p.read_text())]
    assert not bad, bad
