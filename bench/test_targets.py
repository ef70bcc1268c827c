"""The performance targets as benchmarks: the full frame (Phong, 8 lights, two of them casting
shadows with 8x8 PCF, 16-sample motion blur) from scenes/motion.toml with six more point
lights, at 640x360 and 3840x2160 (the GPU target: under 5 ms), 8-bit image read back: into a
new numpy array each frame ("new"), or into one page-locked array from Renderer.host_array()
reused frame after frame ("host_array", what a program rendering a sequence would do).
test_full_frame_1m is the same frame with the ball tessellated into 1.05 M triangles (the
GPU target: a 3840x2160 frame alone, read back, under 5 ms), also with the renderer's pass
times off ("untimed": queues without profiling, Renderer.pass_times), where the host's part
is timed too on a device that reads no count back within a frame (a GPU): how long
render_async() takes to queue the frame (extra_info host_queue_ms)."""

import dataclasses
import statistics
import time
from pathlib import Path

import accuracy as acc
import pytest

import clshade

MOTION = Path(__file__).resolve().parent.parent / "scenes" / "motion.toml"
SIZES = [(640, 360)] if acc.QUICK else [(640, 360), (1920, 1080), (3840, 2160)]


@pytest.fixture(scope="module")
def full_scene():
    s = clshade.load_scene(MOTION)
    extra = [clshade.Light(type="point", position=(3.0 * (i % 3) - 3.0, 2.5, 2.0 * (i // 3) - 1.0),
                           diffuse=(0.15, 0.15, 0.12), specular=(0.2, 0.2, 0.2),
                           attenuation=(1.0, 0.2, 0.05)) for i in range(6)]
    lights = [dataclasses.replace(lt, shadows=True) for lt in s.lights] + extra
    assert len(lights) == 8 and sum(lt.shadows for lt in lights) == 2
    return dataclasses.replace(s, lights=lights)


@pytest.fixture(scope="module")
def full_scene_1m(full_scene):
    """The full frame's scene with its ball of 1024 x 512 segments: 1.05 M triangles, most
    of them under a pixel at 3840x2160 (small triangles), beside the ground's large ones."""
    seg = 128 if acc.QUICK else 1024  # (the quick run: 33 k triangles, the code path alone)
    objs = [dataclasses.replace(o, mesh=clshade.sphere(0.5, seg, seg // 2)) if o.name == "ball"
            else o for o in full_scene.objects]
    return dataclasses.replace(full_scene, objects=objs)


def _frame_alone(benchmark, renderer, scene, size, into):
    """The full frame's settings at ``size``, one frame at a time, read into a new array
    each frame or into one host_array() ("untimed": and with pass times off, then one
    timed frame for the stage times)."""
    kw = dict(width=size[0], height=size[1], supersample=1, shadow_filter="pcf:8",
              motion_blur=16)
    if into in ("host_array", "untimed"):
        kw["out"] = renderer.host_array((size[1], size[0], 3))
    renderer.pass_times = into != "untimed"
    try:
        renderer.render(scene, **kw)
        benchmark(renderer.render, scene, **kw)
        if into == "untimed" and renderer.profile.device_counts:
            # the host's part: render_async() returns once it is queued (where no count is
            # read back within the frame: device_counts, a GPU's)
            host = []
            for _ in range(9):
                t0 = time.perf_counter()
                pending = renderer.render_async(scene, **kw)
                host.append((time.perf_counter() - t0) * 1e3)
                pending.result()
            benchmark.extra_info["host_queue_ms"] = round(statistics.median(host), 3)
    finally:
        renderer.pass_times = True
    if into == "untimed":
        renderer.render(scene, **kw)


@pytest.mark.parametrize("into", ["new", "host_array"])
@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_full_frame(benchmark, renderer, full_scene, size, into):
    _frame_alone(benchmark, renderer, full_scene, size, into)
    benchmark.extra_info.update(target="full frame", read_into=into, stages_ms={
        s.name: round(s.ms, 3) for s in renderer.stages})


@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_full_frame_pipelined(benchmark, renderer, full_scene, size):
    """The full frame as a sequence renders it: each round queues one frame with
    render_async() and takes the result of the one queued before (two in flight, two
    page-locked arrays in turn), so a round is one frame of steady-state throughput: the
    host prepares a frame while the device renders the previous one.  Latency, one frame
    alone, is test_full_frame's."""
    import collections

    kw = dict(width=size[0], height=size[1], supersample=1, shadow_filter="pcf:8",
              motion_blur=16)
    outs = [renderer.host_array((size[1], size[0], 3)) for _ in range(2)]
    pending, n = collections.deque(), [0]

    def step():
        pending.append(renderer.render_async(full_scene, out=outs[n[0] % 2], **kw))
        n[0] += 1
        if len(pending) > 1:
            pending.popleft().result()

    step()
    benchmark(step)
    while pending:
        pending.popleft().result()
    benchmark.extra_info.update(target="full frame, pipelined (throughput)",
                                read_into="host_array x2", stages_ms={
                                    s.name: round(s.ms, 3) for s in renderer.stages})


@pytest.mark.parametrize("into", ["new", "host_array", "untimed"])
@pytest.mark.parametrize("size", [(640, 360)] if acc.QUICK else [(640, 360), (3840, 2160)],
                         ids=lambda s: f"{s[0]}x{s[1]}")
def test_full_frame_1m(benchmark, renderer, full_scene_1m, size, into):
    _frame_alone(benchmark, renderer, full_scene_1m, size, into)
    tris = sum(o.mesh.triangle_count for o in full_scene_1m.objects)
    benchmark.extra_info.update(target="full frame, 1 M triangles", read_into=into,
                                triangles=tris, stages_ms={
                                    s.name: round(s.ms, 3) for s in renderer.stages})
