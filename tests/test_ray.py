"""Frame ranges on Ray: a local cluster of two workers renders a sequence while one worker is
killed mid-job; every frame exists exactly once, equals the single-process render byte for
byte, and a rerun renders nothing new."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import clshade
from clshade.apps.cli import main
from clshade.apps.output import frame_path

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "scenes" / "motion.toml"

try:
    import ray  # noqa: F401
    HAVE_RAY = True
except ImportError:
    HAVE_RAY = False


def cli(*args, **env):
    e = dict(os.environ, **env)
    return subprocess.run([sys.executable, "-m", "clshade", *map(str, args)],
                          capture_output=True, text=True, env=e, timeout=300, cwd=ROOT)


@pytest.mark.skipif(not HAVE_RAY, reason="needs ray (pip install 'clshade[ray]')")
def test_a_killed_worker_loses_nothing(tmp_path, renderer):
    out = tmp_path / "frames"
    out.mkdir()
    pattern = out / "f_%05d.png"
    marker = tmp_path / "killed"
    args = ["render", SCENE, "--size", "64x36", "--frames", "0:7", "-o", pattern, "--ray",
            "--ray-workers", "2", "--timings", tmp_path / "t.json"]
    p = cli(*args, CLSHADE_FAULT_KILL_FRAME="3", CLSHADE_FAULT_MARKER=str(marker))
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    assert marker.exists()  # a worker did die, on frame 3
    assert "8 rendered, 0 skipped (already complete), 1 retried, 0 missing" in p.stdout
    names = sorted(x.name for x in out.iterdir())
    assert names == [f"f_{f:05d}.png" for f in range(8)]  # each once, no temporaries
    scene = clshade.load_scene(SCENE)
    for f in range(8):
        got = np.asarray(Image.open(frame_path(pattern, f)))
        want = renderer.render(scene, width=64, height=36, time=f / scene.render.fps)
        assert np.array_equal(got, want), f
    import json

    t = json.loads((tmp_path / "t.json").read_text())
    assert len(t["benchmarks"]) == 8 and t["summary"]["retried"] == 1
    again = cli(*args)
    assert again.returncode == 0
    assert "0 rendered, 8 skipped (already complete), 0 retried, 0 missing" in again.stdout


def test_ray_options_are_checked(tmp_path, capsys, monkeypatch):
    out = tmp_path / "f.png"
    assert main(["render", str(SCENE), "-o", str(out), "--ray"]) == 2
    assert "--frames" in capsys.readouterr().err
    assert main(["render", str(SCENE), "-o", str(tmp_path / "v.mp4"), "--frames", "0:1",
                 "--ray"]) == 2
    assert "video" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "ray", None)
    assert main(["render", str(SCENE), "-o", str(out), "--frames", "0:1", "--ray"]) == 2
    err = capsys.readouterr().err
    assert "clshade[ray]" in err and len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_printf_frame_patterns():
    assert frame_path(Path("out/frame_%05d.png"), 7).name == "frame_00007.png"
    assert frame_path(Path("out/f%d.png"), 12).name == "f12.png"
    assert frame_path(Path("out/shot.png"), 3).name == "shot_0003.png"


@pytest.mark.skipif(not HAVE_RAY, reason="needs ray (pip install 'clshade[ray]')")
def test_a_bad_shader_on_ray_is_one_clear_error(tmp_path):
    bad = tmp_path / "bad.cl"
    bad.write_text("float3 pixel_shader() { return nope; }\n")
    scene = tmp_path / "s.toml"
    scene.write_text((ROOT / "scenes" / "toon.toml").read_text().replace(
        '"shaders/toon.cl"', f'"{bad}"'))
    p = cli("render", scene, "--size", "32x24", "--frames", "0:1", "-o", tmp_path / "f.png",
            "--ray", "--ray-workers", "1")
    assert p.returncode == 2
    err = [ln for ln in p.stderr.splitlines() if ln.startswith("clshade:")]
    assert len(err) == 1 and "bad.cl:1" in err[0] and "nope" in err[0], p.stderr[-2000:]
    assert not list(tmp_path.glob("f_*.png"))
