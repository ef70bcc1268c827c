"""`clshade figures` writes every figure, and each shows panels that differ from each other."""

import numpy as np
import pytest
from PIL import Image

from clshade.apps.cli import main
from clshade.apps.figures import FIGURES, panel_boxes

W, H = 96, 54


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    assert main(["figures", "--out", str(out), "--size", f"{W}x{H}", "--supersample", "1"]) == 0
    return out


RENDERED = [n for n, f in FIGURES.items() if f.sheet is None]


@pytest.mark.parametrize("name", RENDERED)
def test_each_figure_is_written_with_distinct_panels(figures, name):
    img = np.asarray(Image.open(figures / f"{name}.png").convert("RGB")).astype(float)
    n = img.shape[1] // W  # panels are W wide with small gaps
    boxes = panel_boxes(n, W, H)
    assert img.shape[1] == boxes[-1][2] + 6
    panels = [img[t:b, x0:x1] for x0, t, x1, b in boxes]
    for p in panels:
        assert p.std() > 1.0, "a blank panel"  # (the OpenGL-style depth buffer is near white)
    for a, b in zip(panels, panels[1:], strict=False):
        changed = (np.abs(a - b).max(-1) > 2).mean()
        assert changed > 0.003, f"a panel nearly identical to its neighbour ({changed:.2%})"


def test_figure_options_are_checked(tmp_path, capsys):
    for args, word in ((["--only", "fig99"], "fig99"), (["--size", "8x8"], "--size"),
                       (["--supersample", "0"], "--supersample")):
        assert main(["figures", "--out", str(tmp_path / "f"), *args]) == 2
        err = capsys.readouterr().err
        assert word in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "f").exists()
    assert main(["figures", "--list"]) == 0
    assert "fig19-pcf" in capsys.readouterr().out


def test_the_accuracy_curves_are_drawn_from_the_kept_results(figures):
    img = np.asarray(Image.open(figures / "accuracy-vs-time.png").convert("RGB"))
    assert img.shape[0] > 400 and img.shape[1] > 600
    coloured = (img.max(-1).astype(int) - img.min(-1)) > 60  # the curves, not grey axes
    assert coloured.mean() > 0.005
