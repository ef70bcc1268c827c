"""What shadows cost: PCF kernel sizes, the disk and PCSS filters, and shadow-map sizes.

Each point renders the demo scene at 640x360 with its spot light alone casting shadows, so the
rows differ only in the filter or the map size; `no shadows` is the peer every ratio is against.
"""

import dataclasses
from pathlib import Path

import pytest

import clshade

DEMO = Path(__file__).resolve().parent.parent / "scenes" / "demo.toml"


@pytest.fixture(scope="module")
def spot_scene():
    scene = clshade.load_scene(DEMO)
    lights = [dataclasses.replace(scene.lights[0], shadows=True),
              dataclasses.replace(scene.lights[1], shadows=False)]
    return dataclasses.replace(scene, lights=lights)


def _bench(benchmark, renderer, scene, **kw):
    renderer.render(scene, width=640, height=360, supersample=1, **kw)
    benchmark(renderer.render, scene, width=640, height=360, supersample=1, **kw)
    benchmark.extra_info["stages_ms"] = {s.name: round(s.ms, 3) for s in renderer.stages}


def test_no_shadows(benchmark, renderer, spot_scene):
    off = dataclasses.replace(spot_scene, lights=[dataclasses.replace(lt, shadows=False)
                                                  for lt in spot_scene.lights])
    _bench(benchmark, renderer, off)


@pytest.mark.parametrize("filt", ["hard", "pcf:2", "pcf:4", "pcf:8", "bilinear:2", "disk:16",
                                  "disk:32", "pcss:16"])
def test_shadow_filter(benchmark, renderer, spot_scene, filt):
    _bench(benchmark, renderer, spot_scene, shadow_filter=filt)


@pytest.mark.parametrize("size", [128, 512, 1024, 2048, 4096])
def test_shadow_map_size(benchmark, renderer, spot_scene, size):
    _bench(benchmark, renderer, spot_scene, shadow_map_size=size)
