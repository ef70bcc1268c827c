"""clshade next to a peer, the same scene in the same run: pyrender (OpenGL through Mesa's
llvmpipe on a CPU, or the GPU's own driver) renders scenes/demo.toml with its spot light
casting shadows, and clshade renders the same meshes, camera, lights and resolution with hard
and with 4x4 PCF shadows.  Compare the rows' times: the ratio is the claim.

pyrender lives in its own virtual environment (see bench/peers/README.md): set
CLSHADE_PYRENDER_PYTHON to its python, or create bench/peers/.venv; without it the peer rows
are skipped.
"""

import dataclasses
import os
import shutil
import statistics
import subprocess
import time
from pathlib import Path

import accuracy as acc
import pytest

import clshade

ROOT = Path(__file__).resolve().parent.parent
DEMO = ROOT / "scenes" / "demo.toml"
SIZES = [(640, 360)] if acc.QUICK else [(640, 360), (1920, 1080), (3840, 2160)]


def _peer_python():
    p = os.environ.get("CLSHADE_PYRENDER_PYTHON")
    if p:
        return shutil.which(p) or (p if Path(p).exists() else None)
    p = ROOT / "bench" / "peers" / ".venv" / "bin" / "python"
    return str(p) if p.exists() else None


@pytest.fixture(scope="module")
def spot_shadowed():
    s = clshade.load_scene(DEMO)
    lights = [dataclasses.replace(lt, shadows=lt.type == "spot") for lt in s.lights]
    return dataclasses.replace(s, lights=lights)


class Peer:
    def __init__(self, python, width, height, scene=DEMO, shadows="spot"):
        self.p = subprocess.Popen(
            [python, str(ROOT / "bench" / "peers" / "pyrender_peer.py"), str(scene), str(width),
             str(height), "--shadows", shadows], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True)
        line = self.p.stdout.readline()
        if not line.startswith("ready"):
            raise RuntimeError(f"pyrender did not start: {self.p.stderr.read()[-2000:]}")
        self.gl_renderer = line.split(" ", 1)[1].strip()

    def frame(self):
        self.p.stdin.write("frame\n")
        self.p.stdin.flush()
        assert self.p.stdout.readline().strip() == "ok"

    def close(self):
        self.p.stdin.write("quit\n")
        self.p.stdin.flush()
        self.p.wait(timeout=60)


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_pyrender_hard_shadows(benchmark, size):
    python = _peer_python()
    if python is None:
        pytest.skip("no pyrender environment (bench/peers/README.md)")
    peer = Peer(python, *size)
    try:
        peer.frame()
        benchmark(peer.frame)
    finally:
        peer.close()
    benchmark.extra_info.update(peer="pyrender", gl_renderer=peer.gl_renderer,
                                shadows="spot, hard (pyrender's)")


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("filt", ["hard", "pcf:4"])
def test_clshade_same_scene(benchmark, renderer, spot_shadowed, size, filt):
    kw = dict(width=size[0], height=size[1], supersample=1, shadow_filter=filt)
    renderer.render(spot_shadowed, **kw)
    benchmark(renderer.render, spot_shadowed, **kw)
    benchmark.extra_info.update(peer="clshade", shadows=f"spot, {filt}",
                                stages_ms={s.name: round(s.ms, 3) for s in renderer.stages})


def in_turn(benchmark, frames: dict, rounds: int) -> dict:
    """Each of ``frames`` (name: callable) timed in turn, round after round, each round one
    benchmark round (after one untimed round); each one's own min and median ms."""
    out = {name: [] for name in frames}

    def one_round():
        for name, frame in frames.items():
            t0 = time.perf_counter()
            frame()
            out[name].append(time.perf_counter() - t0)

    for frame in frames.values():
        frame()
    benchmark.pedantic(one_round, rounds=rounds, iterations=1)
    return {k: {"min_ms": round(min(v) * 1e3, 3),
                "median_ms": round(statistics.median(v) * 1e3, 3)} for k, v in out.items()}


def alternate(benchmark, peer, render, rounds: int) -> dict:
    """pyrender's frame (``peer``) and clshade's (``render()``) timed in turn (in_turn)."""
    return in_turn(benchmark, {"pyrender": peer.frame, "clshade": render}, rounds)


@pytest.mark.parametrize("filt", ["pcf:4"])
def test_alternating_with_pyrender(benchmark, renderer, spot_shadowed, filt):
    """The target's ratio on a noisy machine: pyrender's frame and clshade's (640x360, PCF
    4x4) timed in turn, round after round, so both see the same moments of the machine; each
    round's pair is one benchmark round, the two renderers' own times in extra_info."""
    python = _peer_python()
    if python is None:
        pytest.skip("no pyrender environment (bench/peers/README.md)")
    w, h = 640, 360
    kw = dict(width=w, height=h, supersample=1, shadow_filter=filt)
    peer = Peer(python, w, h)
    try:
        stats = alternate(benchmark, peer, lambda: renderer.render(spot_shadowed, **kw),
                          3 if acc.QUICK else 60)
    finally:
        peer.close()
    benchmark.extra_info.update(
        peer="pyrender vs clshade, alternating", gl_renderer=peer.gl_renderer,
        shadows=f"spot; pyrender hard, clshade {filt}", times=stats,
        ratio_median=round(stats["pyrender"]["median_ms"] / stats["clshade"]["median_ms"], 2),
        ratio_min=round(stats["pyrender"]["min_ms"] / stats["clshade"]["min_ms"], 2))
