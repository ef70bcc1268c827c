"""How far the per-pixel passes and a shadow pass are from their memory floor, on the device
they run on:

    pytest bench/test_floor.py --benchmark-json=bench/results/NAME.json

The floor of a pass is a kernel that reads the same buffers and writes the same output and
does nothing else (a copy). test_floor_copy times it; test_floor_shade times the frame whose
'shade' pass (the demo scene at 1920x1080 through the G-buffer, PCF 4x4) it is the floor of,
with the shade pass's own time in extra_info, so the report gives the pass over its floor.
test_floor_shadow_pass times the 2048^2 depth-only shadow pass of the sweep's 1 M-triangle
scene (bench/test_raster_sweep.py; its vertices, setup, binning and raster), and
test_floor_shadow_copy its floor: a kernel that reads the pass's triangles and a vertex
of each and writes every texel of the map.  test_floor_shade_lanes times the shade pass of
the demo, with its lights unshadowed and with its two shadowed lights (PCF 4x4), a sample a
work-item (in vectors) and in the profile's scalar lanes (DeviceProfile.shade_lanes,
lighting_scalar.h), in turn, round by round (on devices whose profile has lanes).
test_floor_shade_parts times the shade pass with the demo's lights unshadowed, with hard
shadows and with PCF 4x4, in turn: what the equation, the receivers and the taps each add.
"""

import dataclasses

import accuracy as acc
import numpy as np
import pytest

import clshade

SIZE = (640, 360) if acc.QUICK else (1920, 1080)

SHADOW_COUNT = 10_000 if acc.QUICK else 1_000_000
SHADOW_MAP = 2048

SHADOW_COPY = r"""
__kernel void floor_shadow(__global const uint4 *tris, __global const float4 *clip,
                           const uint ntris, __global float *map, const uint texels)
{
    const uint i = get_global_id(0);
    const float z = i < ntris ? clip[tris[i].x].z : 0.0f;
    if (i < texels)
        map[i] = z;
}
"""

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


def _unshadowed(tmp_path):
    """The demo scene with no light casting shadows."""
    text = (acc.ROOT / "scenes" / "demo.toml").read_text().replace("shadows = true",
                                                                     "shadows = false")
    (tmp_path / "unshadowed.toml").write_text(text)
    return clshade.load_scene(tmp_path / "unshadowed.toml")


def _in_turn(benchmark, cases, shade) -> dict:
    """``shade(case)`` (a shade pass's ms) for each of ``cases``, once to build and warm
    them, then in turn, round by round: each case's median ms."""
    times = {k: [] for k in cases}
    for k in cases:
        shade(k)

    def rounds():
        for k in cases:
            times[k].append(shade(k))

    benchmark.pedantic(rounds, rounds=7, iterations=1)
    return {k: float(np.median(v)) for k, v in times.items()}


def test_floor_shade(benchmark, gbuffer_path):
    r, s = gbuffer_path, _scene()
    kw = dict(width=SIZE[0], height=SIZE[1], supersample=1, shadow_filter="pcf:4")
    r.render(s, **kw)
    shade = []

    def frame():
        r.render(s, **kw)
        shade.append(next(p.ms for p in r.stages if p.name == "shade"))

    benchmark(frame)
    detail = next(p.detail for p in r.stages if p.name == "shade")
    lanes = r.profile.shade_lanes if "scalar" in detail else 0
    benchmark.extra_info.update(floor={"pass": "shade", "of": "shade_pixels"
                                       + (f" in {lanes} scalar lanes" if lanes else "")
                                       + ", PCF 4x4",
                                       "size": f"{SIZE[0]}x{SIZE[1]}",
                                       "pass_ms": float(np.median(shade))})


@pytest.mark.parametrize("shadowed", [False, True], ids=["unshadowed", "shadowed"])
def test_floor_shade_lanes(benchmark, gbuffer_path, tmp_path, shadowed):
    r = gbuffer_path
    lanes = r.profile.shade_lanes
    if not lanes:
        pytest.skip("this device's profile shades a sample a work-item")
    if shadowed:
        s, of = _scene(), "the demo's two shadowed lights, PCF 4x4"
    else:
        s, of = _unshadowed(tmp_path), "the demo's lights unshadowed"
    kw = dict(width=SIZE[0], height=SIZE[1], supersample=1, shadow_filter="pcf:4")
    before = r.profile
    names = {0: "a sample a work-item", lanes: f"{lanes} scalar lanes"}

    def shade(k):
        r.profile = dataclasses.replace(before, shade_lanes=k)
        r.render(s, **kw)
        return next(p.ms for p in r.stages if p.name == "shade")

    try:
        medians = _in_turn(benchmark, names, shade)
    finally:
        r.profile = before
    benchmark.extra_info.update(
        shade_lanes={"size": f"{SIZE[0]}x{SIZE[1]}", "lanes": lanes, "of": of},
        times={names[k]: {"median_ms": v} for k, v in medians.items()})


def test_floor_shade_parts(benchmark, gbuffer_path, tmp_path):
    """What the shade pass's time over its floor goes to: the demo at SIZE with its lights
    unshadowed (the equation alone), with its two shadowed lights and hard shadows (a tap
    each: the receivers' cost, their map positions, biased depths and slopes), and with PCF
    4x4 (the taps' cost on top), in turn, round by round."""
    r = gbuffer_path
    shadowed = _scene()
    cases = {"unshadowed": (_unshadowed(tmp_path), "pcf:4"), "hard": (shadowed, "hard"),
             "pcf 4x4": (shadowed, "pcf:4")}

    def shade(k):
        s, filt = cases[k]
        r.render(s, width=SIZE[0], height=SIZE[1], supersample=1, shadow_filter=filt)
        return next(p.ms for p in r.stages if p.name == "shade")

    medians = _in_turn(benchmark, cases, shade)
    benchmark.extra_info.update(shade_parts={"size": f"{SIZE[0]}x{SIZE[1]}"},
                                times={k: {"median_ms": v} for k, v in medians.items()})


def test_floor_copy(benchmark, renderer):
    import pyopencl as cl

    n = SIZE[0] * SIZE[1]
    prg = cl.Program(renderer.ctx, COPY).build()
    mf = cl.mem_flags
    bufs = [cl.Buffer(renderer.ctx, mf.READ_WRITE, b * n) for b in (16, 16, 4, 16)]
    # every buffer written before it is read: on a CPU an allocation never written reads as
    # the operating system's one shared zero page, from cache, and would halve the floor
    for buf, size, value in zip(bufs, (16, 16, 4, 16), (np.float32(0.5), np.float32(0.25),
                                                        np.int32(0), np.float32(0)),
                                strict=True):
        cl.enqueue_fill_buffer(renderer.queue, buf, value, 0, size * n)
    renderer.queue.finish()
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


@pytest.fixture(scope="module")
def shadow_scene(tmp_path_factory):
    from test_raster_sweep import sweep_toml

    p = tmp_path_factory.mktemp("floor") / "shadow.toml"
    p.write_text(sweep_toml(SHADOW_COUNT, (640, 360), True))
    return clshade.load_scene(p)


def test_floor_shadow_pass(benchmark, renderer, shadow_scene):
    renderer.render(shadow_scene)
    shadow = []

    def frame():
        renderer.render(shadow_scene)
        shadow.append(next(p.ms for p in renderer.stages if p.name == "shadow[0]"))

    benchmark(frame)
    tris = sum(o.mesh.triangle_count for o in shadow_scene.objects)
    benchmark.extra_info.update(floor={"pass": "shadow", "of": "the depth-only shadow pass",
                                       "size": f"{SHADOW_MAP}x{SHADOW_MAP}", "triangles": tris,
                                       "pass_ms": float(np.median(shadow))})


def test_floor_shadow_copy(benchmark, renderer, shadow_scene):
    import pyopencl as cl

    tris = sum(o.mesh.triangle_count for o in shadow_scene.objects)
    verts = sum(len(o.mesh.positions) for o in shadow_scene.objects)
    texels = SHADOW_MAP * SHADOW_MAP
    prg = cl.Program(renderer.ctx, SHADOW_COPY).build()
    mf = cl.mem_flags
    idx, first = np.zeros((tris, 4), np.uint32), [0, 0]  # the scene's own triangles
    for o in shadow_scene.objects:
        n = o.mesh.triangle_count
        idx[first[0]:first[0] + n, :3] = o.mesh.faces + first[1]
        first[0] += n
        first[1] += len(o.mesh.positions)
    tri_buf = cl.Buffer(renderer.ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=idx)
    clip = cl.Buffer(renderer.ctx, mf.READ_ONLY | mf.COPY_HOST_PTR,
                     hostbuf=np.zeros((verts, 4), np.float32))
    out = cl.Buffer(renderer.ctx, mf.READ_WRITE, 4 * texels)
    times = []

    def run():
        ev = prg.floor_shadow(renderer.queue, (max(tris, texels),), None, tri_buf, clip,
                              np.uint32(tris), out, np.uint32(texels))
        ev.wait()
        times.append((ev.profile.end - ev.profile.start) * 1e-6)

    run()
    benchmark(run)
    benchmark.extra_info.update(floor={"pass": "shadow copy", "of": "the shadow pass's buffers",
                                       "size": f"{SHADOW_MAP}x{SHADOW_MAP}", "triangles": tris,
                                       "pass_ms": float(np.median(times))})
