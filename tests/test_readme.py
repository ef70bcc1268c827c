"""The README's Python runs as written: each ```python block, in a fresh process, from an
empty folder (bundled scenes by name), with the smaller sizes its <!-- readme-test: ... -->
comment gives, where the block renders 4K frames or long sequences."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TEXT = (ROOT / "README.md").read_text()
BLOCKS = [(m.group(1), m.group(2)) for m in re.finditer(
    r"(?:<!-- readme-test: (.*?) -->\n)?```python\n(.*?)```", TEXT, re.S)]


def _smaller(code: str, spec: str | None) -> str:
    for pair in (spec or "").split(","):
        if pair.strip():
            a, b = (x.strip() for x in pair.split("=>"))
            assert a in code, f"readme-test: {a!r} is not in the block"
            code = code.replace(a, b)
    return code


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_a_readme_block_runs(tmp_path, index):
    spec, code = BLOCKS[index]
    p = subprocess.run([sys.executable, "-c", _smaller(code, spec)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    assert list(tmp_path.rglob("*.png")), "the block writes images"
