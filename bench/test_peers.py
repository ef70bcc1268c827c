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
import subprocess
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
    def __init__(self, python, width, height):
        self.p = subprocess.Popen(
            [python, str(ROOT / "bench" / "peers" / "pyrender_peer.py"), str(DEMO), str(width),
             str(height), "--shadows", "spot"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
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
