"""What motion blur costs: sample counts and methods, against the same frame unblurred.

Each point renders scenes/motion.toml (a camera pan, a ball flying past, a spinning cube) at
640x360 with shadows off, so the rows differ only in the blur; `no blur` is the peer every
ratio is against, and `reference:N` (N whole sub-frames) shows what the ground truth costs.
"""

import dataclasses
from pathlib import Path

import pytest

import clshade

MOTION = Path(__file__).resolve().parent.parent / "scenes" / "motion.toml"


@pytest.fixture(scope="module")
def scene():
    s = clshade.load_scene(MOTION)
    return dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=False)
                                          for lt in s.lights])


def _bench(benchmark, renderer, scene, **kw):
    renderer.render(scene, width=640, height=360, supersample=1, **kw)
    benchmark(renderer.render, scene, width=640, height=360, supersample=1, **kw)
    benchmark.extra_info["stages_ms"] = {s.name: round(s.ms, 3) for s in renderer.stages}


def test_no_blur(benchmark, renderer, scene):
    _bench(benchmark, renderer, scene, motion_blur=0)


@pytest.mark.parametrize("samples", [4, 8, 16, 32, 64])
def test_velocity_samples(benchmark, renderer, scene, samples):
    _bench(benchmark, renderer, scene, motion_blur=samples, motion_blur_method="velocity")


@pytest.mark.parametrize("samples", [8, 16, 32])
def test_camera_samples(benchmark, renderer, scene, samples):
    _bench(benchmark, renderer, scene, motion_blur=samples, motion_blur_method="camera")


@pytest.mark.parametrize("subframes", [8, 32])
def test_reference(benchmark, renderer, scene, subframes):
    _bench(benchmark, renderer, scene, motion_blur=subframes, motion_blur_method="reference")
