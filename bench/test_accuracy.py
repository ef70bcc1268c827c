"""What accuracy costs in time: every point is a whole frame timed by pytest-benchmark, with
its error against an independent reference (bench/accuracy.py) in extra_info.

    pytest bench/test_accuracy.py --benchmark-json=bench/results/NAME.json
    python bench/report.py bench/results/NAME.json      # the table and the picture

Techniques and their error metric:
  shadow filters, shadow-map sizes   mismatch vs a point light's rays; MAE vs an area light
  motion-blur samples, per method    PSNR vs the mean of many sub-frames
  sphere tessellation, per shading   mean 8-bit error vs the lighting equation in numpy
"""

import accuracy as acc
import pytest

Q = acc.QUICK


def _record(benchmark, renderer, technique, setting, errors):
    benchmark.extra_info.update(technique=technique, setting=str(setting), error=errors,
                                stages_ms={s.name: round(s.ms, 3) for s in renderer.stages})


def _time(benchmark, renderer, scene, **kw):
    img = renderer.render_float(scene, **kw)  # warm: programs built, buffers sized
    benchmark(renderer.render_float, scene, **kw)
    return img


# ------------------------------------------------------------------ shadows

FILTERS = ["hard", "pcf:4", "pcss:16"] if Q else [
    "hard", "pcf:2", "pcf:4", "pcf:8", "bilinear:2", "bilinear:4", "disk:16", "disk:32",
    "pcss:16", "pcss:32", "pcss:64"]
MAP_SIZES = [256, 1024] if Q else [128, 256, 512, 1024, 2048, 4096]
SHADOW_SIZE = (160, 120) if Q else (320, 240)


def _family(f: str) -> str:
    return f.split(":")[0]


@pytest.mark.parametrize("filt", FILTERS)
def test_shadow_filter(benchmark, renderer, filt):
    scene = acc.shadow_scene(SHADOW_SIZE)
    img = _time(benchmark, renderer, scene, shadow_filter=filt, shadow_map_size=1024)
    _record(benchmark, renderer, f"shadow filter: {_family(filt)}", filt,
            acc.shadow_errors(img, SHADOW_SIZE))


@pytest.mark.parametrize("size", MAP_SIZES)
@pytest.mark.parametrize("filt", ["hard", "pcf:4"])
def test_shadow_map_size(benchmark, renderer, size, filt):
    scene = acc.shadow_scene(SHADOW_SIZE)
    img = _time(benchmark, renderer, scene, shadow_filter=filt, shadow_map_size=size)
    _record(benchmark, renderer, f"shadow map size, {filt}", size,
            acc.shadow_errors(img, SHADOW_SIZE))


# ------------------------------------------------------------------ motion blur

SAMPLES = [4, 16] if Q else [1, 2, 4, 8, 16, 32, 64]
SUBFRAMES = [8] if Q else [2, 4, 8, 16, 32]
MOTION_SIZE = (160, 90) if Q else (320, 180)


@pytest.mark.parametrize("samples", SAMPLES)
@pytest.mark.parametrize("method", ["velocity", "camera"])
def test_motion_blur(benchmark, renderer, method, samples):
    scene = acc.motion_scene(MOTION_SIZE)
    img = _time(benchmark, renderer, scene, motion_blur=samples, motion_blur_method=method)
    _record(benchmark, renderer, f"motion blur: {method}", samples,
            acc.motion_errors(renderer, img, MOTION_SIZE))


@pytest.mark.parametrize("subframes", SUBFRAMES)
def test_motion_blur_reference(benchmark, renderer, subframes):
    scene = acc.motion_scene(MOTION_SIZE)
    img = _time(benchmark, renderer, scene, motion_blur=subframes,
                motion_blur_method="reference")
    _record(benchmark, renderer, "motion blur: sub-frames", subframes,
            acc.motion_errors(renderer, img, MOTION_SIZE))


def test_motion_no_blur(benchmark, renderer):
    scene = acc.motion_scene(MOTION_SIZE)
    img = _time(benchmark, renderer, scene, motion_blur=0)
    _record(benchmark, renderer, "motion blur: none", 0,
            acc.motion_errors(renderer, img, MOTION_SIZE))


# ------------------------------------------------------------------ lighting

SEGMENTS = [16, 128] if Q else [8, 16, 32, 64, 128, 256, 512]
LIGHT_SIZE = (128, 96) if Q else (256, 192)


@pytest.mark.parametrize("segments", SEGMENTS)
@pytest.mark.parametrize("shading", ["phong", "gouraud"])
def test_lighting_tessellation(benchmark, renderer, shading, segments):
    scene = acc.lighting_scene(segments, LIGHT_SIZE)
    img = _time(benchmark, renderer, scene, shading=shading)
    _record(benchmark, renderer, f"lighting: {shading}", segments,
            acc.lighting_errors(img, LIGHT_SIZE))
