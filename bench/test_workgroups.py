"""Work-group sizes of the per-sample and per-tile kernels (Renderer.work_group; None lets the
driver choose), and the rasteriser's tile sizes (Renderer.tile_size for the view and
Renderer.shadow_tile_size for the shadow maps: 4, 8 or 16 pixels a side),
on scenes/motion.toml (camera and objects moving, 16-sample blur) at 640x360, whose sample
count every size here divides.  The rows are the same image: these sizes change the cost,
never the bytes."""

from pathlib import Path

import accuracy as acc
import numpy as np
import pytest

import clshade

MOTION = Path(__file__).resolve().parent.parent / "scenes" / "motion.toml"
SIZES = [None, 64] if acc.QUICK else [None, 8, 16, 32, 64, 128, 256]
TILES = [8] if acc.QUICK else [4, 8, 16]


@pytest.fixture(scope="module")
def scene():
    return clshade.load_scene(MOTION)


@pytest.fixture(scope="module")
def reference_image(renderer, scene):
    renderer.work_group = None
    return renderer.render(scene, width=640, height=360)


def _same_image_timed(benchmark, renderer, scene, reference_image, knob, value, default):
    """Time the frame with renderer.<knob> = value (then back to default); it must be the
    reference image's bytes.  Returns the stages' times."""
    setattr(renderer, knob, value)
    try:
        img = renderer.render(scene, width=640, height=360)
        benchmark(renderer.render, scene, width=640, height=360)
        stages = {s.name: round(s.ms, 3) for s in renderer.stages}
    finally:
        setattr(renderer, knob, default)
    assert np.array_equal(img, reference_image)
    return stages


@pytest.mark.parametrize("group", SIZES, ids=lambda g: f"wg{g or 'auto'}")
def test_work_group_size(benchmark, renderer, scene, reference_image, group):
    stages = _same_image_timed(benchmark, renderer, scene, reference_image, "work_group",
                               group, None)
    benchmark.extra_info.update(work_group=group or "auto", stages_ms=stages)


@pytest.mark.parametrize("tile", TILES, ids=lambda t: f"tile{t}")
def test_raster_tile_size(benchmark, renderer, scene, reference_image, tile):
    stages = _same_image_timed(benchmark, renderer, scene, reference_image, "tile_size", tile, 8)
    benchmark.extra_info.update(tile_size=tile, stages_ms=stages)


@pytest.mark.parametrize("tile", TILES, ids=lambda t: f"shadowtile{t}")
def test_shadow_tile_size(benchmark, renderer, scene, reference_image, tile):
    default = renderer.shadow_tile_size
    stages = _same_image_timed(benchmark, renderer, scene, reference_image, "shadow_tile_size",
                               tile, default)
    benchmark.extra_info.update(shadow_tile_size=tile, stages_ms=stages)
