"""How far the per-pixel passes are from their memory floor, on the device they run on:

    pytest bench/test_floor.py --benchmark-json=bench/results/NAME.json

The floor of a pass is a kernel that reads the same buffers and writes the same output and
does nothing else (a copy). test_floor_copy times it; test_floor_shade times the frame whose
'shade' pass (the demo scene at 1920x1080 through the G-buffer, PCF 4x4) it is the floor of,
with the shade pass's own time in extra_info, so the report gives the pass over its floor.
"""

import dataclasses

import accuracy as acc
import numpy as np
import pytest

import clshade

SIZE = (640, 360) if acc.QUICK else (1920, 1080)

COPY = r"""
__kernel void floor_shade(__global const float4 *gb_normal, __global const float4 *gb_pos,
                          __global const int *gb_obj, __global float4 *out)
{
    const int i = get_global_id(0);
    out[i] = gb_obj[i] < 0 ? (float4)(0.0f) : gb_normal[i] + gb_pos[i];
}
"""


@pytest.fixture(scope="module")
def gbuffer_path(renderer):
    """The renderer with shading through the G-buffer (no fused shade_visible)."""
    before = renderer.profile
    renderer.profile = dataclasses.replace(before, direct_shading=False)
    yield renderer
    renderer.profile = before


def _scene():
    return clshade.load_scene("demo")


def test_floor_shade(benchmark, gbuffer_path):
    r, s = gbuffer_path, _scene()
    kw = dict(width=SIZE[0], height=SIZE[1], supersample=1, shadow_filter="pcf:4")
    r.render(s, **kw)
    shade = []

    def frame():
        r.render(s, **kw)
        shade.append(next(p.ms for p in r.stages if p.name == "shade"))

    benchmark(frame)
    benchmark.extra_info.update(floor={"pass": "shade", "of": "shade_pixels, PCF 4x4",
                                       "size": f"{SIZE[0]}x{SIZE[1]}",
                                       "pass_ms": float(np.median(shade))})


def test_floor_copy(benchmark, renderer):
    import pyopencl as cl

    n = SIZE[0] * SIZE[1]
    prg = cl.Program(renderer.ctx, COPY).build()
    mf = cl.mem_flags
    bufs = [cl.Buffer(renderer.ctx, mf.READ_WRITE, b * n) for b in (16, 16, 4, 16)]
    cl.enqueue_fill_buffer(renderer.queue, bufs[2], np.int32(0), 0, 4 * n)
    times = []

    def run():
        ev = prg.floor_shade(renderer.queue, (n,), None, *bufs)
        ev.wait()
        times.append((ev.profile.end - ev.profile.start) * 1e-6)

    run()
    benchmark(run)
    benchmark.extra_info.update(floor={"pass": "copy", "of": "shade's buffers",
                                       "size": f"{SIZE[0]}x{SIZE[1]}",
                                       "pass_ms": float(np.median(times))})
