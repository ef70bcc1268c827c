"""Whole frames and stages of the demo scene, and the shading modes side by side.

Run:  pytest bench                      (pytest-benchmark; add --benchmark-json=FILE to keep)
Ratios between rows of one run are what these numbers are for: on a CPU device absolute times
depend on the machine.
"""

from pathlib import Path

import accuracy as acc
import pytest

import clshade

DEMO = Path(__file__).resolve().parent.parent / "scenes" / "demo.toml"


@pytest.fixture(scope="module")
def demo():
    return clshade.load_scene(DEMO)


SIZES = [(320, 180), (640, 360)] if acc.QUICK else [(320, 180), (640, 360), (1280, 720),
                                                      (1920, 1080), (3840, 2160)]


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_frame_resolution(benchmark, renderer, demo, size):
    w, h = size
    renderer.render(demo, width=w, height=h, supersample=1)
    benchmark(renderer.render, demo, width=w, height=h, supersample=1)
    benchmark.extra_info["stages_ms"] = {s.name: round(s.ms, 3) for s in renderer.stages}


@pytest.mark.parametrize("shading", ["phong", "blinn", "gouraud", "flat"])
def test_frame_shading(benchmark, renderer, demo, shading):
    renderer.render(demo, width=640, height=360, supersample=1, shading=shading)
    benchmark(renderer.render, demo, width=640, height=360, supersample=1, shading=shading)
    benchmark.extra_info["stages_ms"] = {s.name: round(s.ms, 3) for s in renderer.stages}


@pytest.mark.parametrize("segments", [32, 256, 1024], ids=lambda s: f"sphere{s}")
def test_frame_triangles(benchmark, renderer, segments):
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=640, height=360),
        lights=[clshade.Light(type="directional", direction=(0, -1, -1))],
        objects=[clshade.Object(mesh=clshade.sphere(1.0, segments, segments // 2))])
    renderer.render(scene)
    benchmark(renderer.render, scene)
    tris = scene.objects[0].mesh.triangle_count
    benchmark.extra_info["triangles"] = tris
    benchmark.extra_info["stages_ms"] = {s.name: round(s.ms, 3) for s in renderer.stages}


@pytest.mark.parametrize("count", [1, 8, 32])
def test_frame_lights(benchmark, renderer, demo, count):
    """1, 8 and 32 point lights on the demo scene (no shadows): the shading kernel is
    specialised for the count, so the cost per light is what the rows show."""
    import dataclasses

    lights = [clshade.Light(type="point", position=(4.0 * (i % 8) / 7 - 2.0, 3.0,
                                                    2.0 * (i // 8) - 3.0),
                            diffuse=(0.8 / count,) * 3, specular=(0.5 / count,) * 3,
                            attenuation=(1.0, 0.1, 0.02)) for i in range(count)]
    scene = dataclasses.replace(demo, lights=lights)
    renderer.render(scene, width=640, height=360, supersample=1)
    benchmark(renderer.render, scene, width=640, height=360, supersample=1)
    benchmark.extra_info["lights"] = count
    benchmark.extra_info["stages_ms"] = {s.name: round(s.ms, 3) for s in renderer.stages}
