"""Frame ranges on Ray: a local cluster of two workers renders a sequence while one worker is
killed mid-job; every frame exists exactly once, equals the single-process render byte for
byte, and a rerun renders nothing new.  With CLSHADE_DEVICE naming a GPU (on a GPU machine)
the workers are GPU workers, one a GPU, and the killed one is a GPU worker."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import clshade
from clshade.apps.cli import main
from clshade.apps.output import frame_path
from clshade.gpu.device import is_gpu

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
    # it held two chunks (one rendering, one queued behind): their unwritten frames retried
    chunk = int(re.search(r"chunks of (\d+) frames", p.stdout).group(1))
    m = re.search(r"8 rendered, 0 skipped \(already complete\), (\d) retried, 0 missing",
                  p.stdout)
    assert m and 1 <= int(m.group(1)) <= 2 * chunk, p.stdout[-2000:]
    names = sorted(x.name for x in out.iterdir())
    assert names == [f"f_{f:05d}.png" for f in range(8)]  # each once, no temporaries
    scene = clshade.load_scene(SCENE)
    for f in range(8):
        got = np.asarray(Image.open(frame_path(pattern, f)))
        want = renderer.render(scene, width=64, height=36, time=f / scene.render.fps)
        assert np.array_equal(got, want), f
    import json

    t = json.loads((tmp_path / "t.json").read_text())
    assert len(t["benchmarks"]) == 8 and t["summary"]["retried"] == int(m.group(1))
    # the workers rendered on this suite's device: GPU workers where it is a GPU
    # (CLSHADE_DEVICE names one), each on the GPU Ray gave it
    assert {b["extra_info"]["device"] for b in t["benchmarks"]} == {renderer.device_entry.label}
    assert (t["summary"]["gpus_per_worker"] > 0) == is_gpu(renderer.device)
    for b in t["benchmarks"]:  # each frame's time, split
        x = b["extra_info"]
        assert x["render_ms"] > 0 and x["encode_ms"] > 0 and x["write_ms"] > 0
        assert "shade" in x["stages_ms"] and x["readback_ms"] >= 0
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
    for opts, flag in ((["--ray-gpus", "nan"], "--ray-gpus"), (["--ray-gpus", "-1"], "--ray-gpus"),
                       (["--ray-chunk", "0"], "--ray-chunk")):
        assert main(["render", str(SCENE), "-o", str(out), "--frames", "0:1", "--ray",
                     *opts]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"clshade: {flag}: "), err
    for opts, flag in ((["--frames", "0:1", "--ray-gpus", "1"], "--ray-gpus"),
                       (["--frames", "0:1", "--ray-chunk", "2"], "--ray-chunk"),
                       (["--timings", str(tmp_path / "t.json")], "--timings")):
        assert main(["render", str(SCENE), "-o", str(out), *opts]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"clshade: {flag}: "), err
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


def _renders(renderer, frames, size=(64, 36)):
    scene = clshade.load_scene(SCENE)
    return {f: renderer.render(scene, width=size[0], height=size[1],
                               time=f / scene.render.fps) for f in frames}


@pytest.mark.skipif(not HAVE_RAY, reason="needs ray (pip install 'clshade[ray]')")
def test_a_worker_dying_mid_chunk_leaves_whole_frames(tmp_path, renderer):
    """Chunks of four frames: the worker given 4..7 dies on frame 5 while frame 4 may be
    being written; 5..7 (and 4, unless it was finished) go to a new worker (and 0..3 too,
    as far as they were unwritten, where one worker held both chunks: one GPU), and what
    the dead one half-wrote is removed."""
    pattern = tmp_path / "f_####.png"
    p = cli("render", SCENE, "--size", "64x36", "--frames", "0:7", "-o", pattern, "--ray",
            "--ray-workers", "2", "--ray-chunk", "4", CLSHADE_FAULT_KILL_FRAME="5",
            CLSHADE_FAULT_MARKER=str(tmp_path / "killed"))
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    m = re.search(r"8 rendered, 0 skipped \(already complete\), (\d) retried, 0 missing",
                  p.stdout)
    workers = int(re.search(r"on Ray: (\d+) workers", p.stdout).group(1))
    assert m and 3 <= int(m.group(1)) <= (4 if workers > 1 else 8), p.stdout[-2000:]
    assert "chunks of 4 frames" in p.stdout
    assert sorted(x.name for x in tmp_path.iterdir()) == sorted(
        ["killed"] + [f"f_{f:04d}.png" for f in range(8)])  # no temporaries left
    for f, want in _renders(renderer, range(8)).items():
        assert np.array_equal(np.asarray(Image.open(frame_path(pattern, f))), want), f


@pytest.mark.skipif(not HAVE_RAY, reason="needs ray (pip install 'clshade[ray]')")
def test_gpu_workers_sharing_one_gpu(tmp_path, renderer):
    """Two workers of half a GPU each on a cluster of one (Ray's count: no GPU needed).
    Without NVIDIA's library and devices the GPU cannot be found by PCI address: one
    warning says so and which device was used instead, and the frames are still those of
    one process."""
    from clshade.apps.batch import render_on_ray

    paths = {f: frame_path(tmp_path / "f.png", f) for f in range(6)}
    s = render_on_ray(SCENE, range(6), paths, clshade.load_scene(SCENE).render.fps,
                      {"width": 64, "height": 36}, workers=2, local_gpus=1, gpus=0.5,
                      progress=False, device=os.environ.get("CLSHADE_DEVICE"))
    assert s.line() == "6 rendered, 0 skipped (already complete), 0 retried, 0 missing"
    assert s.workers == 2 and s.gpus_per_worker == 0.5 and s.chunk == 1
    assert len({t["worker"] for t in s.timings}) == 2  # both workers rendered
    if any("NVIDIA" in t["device"] for t in s.timings):
        assert s.notes == []  # found by its PCI address
    else:
        assert len(s.notes) == 1 and s.notes[0].startswith("GPU 0: ")
        assert "using" in s.notes[0]
    for f, want in _renders(renderer, range(6)).items():
        assert np.array_equal(np.asarray(Image.open(paths[f])), want), f


@pytest.mark.skipif(not HAVE_RAY, reason="needs ray (pip install 'clshade[ray]')")
def test_gpu_workers_need_a_cluster_with_gpus(tmp_path):
    from clshade.apps.batch import render_on_ray

    paths = {0: tmp_path / "f_0000.png"}
    with pytest.raises(clshade.SceneError, match="no GPUs") as e:
        render_on_ray(SCENE, range(1), paths, 30.0, {"width": 32, "height": 18}, workers=1,
                      local_gpus=0, gpus=1, progress=False)
    assert e.value.key == "--ray-gpus"
    with pytest.raises(clshade.SceneError, match="hold no worker of 2 GPUs"):
        render_on_ray(SCENE, range(1), paths, 30.0, {"width": 32, "height": 18}, workers=1,
                      local_gpus=1, gpus=2, progress=False)
    assert not list(tmp_path.iterdir())
