"""The rasteriser at the scale of real scenes: a triangle-count sweep, clshade's raster paths
and pyrender in the same run.

    pytest bench/test_raster_sweep.py --benchmark-json=bench/results/NAME.json
    CLSHADE_SWEEP_MAX=10000000 ...      # up to 10 M triangles (default: 1 M; 2 M from 2e6)
    CLSHADE_SWEEP_SIZES=1920x1080,3840x2160 ...   # image sizes (default: 1920x1080)

The scene (written as a TOML file, so pyrender loads the very same one): 64 spheres on an
8 x 8 grid filling the view, each tessellated so that the spheres hold the triangle count
(small triangles: a 1 M sweep point is 1 M triangles of a few pixels each at 1080p), over a
ground plane of two screen-filling triangles (large ones), with or without a spot light
casting shadows (a 2048^2 map).  Each row: the whole frame read back to numpy; extra_info
has the triangles, the path, the stages' times and the triangles a second.

Paths: ``tiles`` (every triangle binned into 8x8 tiles, DeviceProfile.small_triangles = 0)
and ``small16`` (triangles whose box is under 16 px a side by 64-bit atomics,
raster_small.cl).
"""

import dataclasses
import math
import os

import accuracy as acc
import pytest
from test_peers import Peer, _peer_python, alternate, in_turn

import clshade

MAX = int(float(os.environ.get("CLSHADE_SWEEP_MAX", "1e6")))
COUNTS = [10_000] if acc.QUICK else [c for c in (10_000, 100_000, 1_000_000, 2_000_000,
                                                 10_000_000) if c <= MAX]
SIZES = [(640, 360)] if acc.QUICK else [
    tuple(int(v) for v in s.split("x"))
    for s in os.environ.get("CLSHADE_SWEEP_SIZES", "1920x1080").split(",")]
PATHS = {"tiles": 0, "small16": 16}
GRID = 8


def segments_for(count: int) -> int:
    """The sphere tessellation (segments, rings = segments / 2: segments^2 triangles) that
    puts ``count`` triangles in the GRID x GRID spheres."""
    return max(6, round(math.sqrt(count / GRID ** 2)))


def sweep_toml(count: int, size, shadow: bool) -> str:
    s = segments_for(count)
    lines = [f"[render]\nwidth = {size[0]}\nheight = {size[1]}\nshadow_filter = \"pcf16\"\n"
             "shadow_map_size = 2048\n",
             "[camera]\nposition = [0.0, 9.0, 9.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 50.0\n",
             f"[[lights]]\ntype = \"spot\"\nposition = [3.0, 10.0, 4.0]\n"
             f"direction = [-0.3, -1.0, -0.4]\nouter_cone = 50.0\ninner_cone = 45.0\n"
             f"shadows = {'true' if shadow else 'false'}\n",
             "[[lights]]\ntype = \"directional\"\ndirection = [0.4, -1.0, 0.2]\n"
             "diffuse = [0.3, 0.3, 0.3]\n",
             "[[objects]]\nmesh = { type = \"plane\", size = 30.0 }\n"]
    for i in range(GRID):
        for j in range(GRID):
            x, z = (i - (GRID - 1) / 2) * 1.6, (j - (GRID - 1) / 2) * 1.6
            lines.append(f"[[objects]]\nmesh = {{ type = \"sphere\", radius = 0.7, "
                         f"segments = {s}, rings = {s // 2} }}\ntranslate = [{x}, 0.7, {z}]\n")
    return "\n".join(lines)


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sweep")
    out = {}
    for count in COUNTS:
        for size in SIZES:
            for shadow in (False, True):
                p = folder / f"sweep_{count}_{size[0]}x{size[1]}_{int(shadow)}.toml"
                p.write_text(sweep_toml(count, size, shadow))
                out[(count, size, shadow)] = p
    return out


def _ids(values):
    return [f"{c // 1000}k" if c < 10**6 else f"{c // 10**6}M" for c in values]


@pytest.mark.parametrize("path", list(PATHS))
@pytest.mark.parametrize("shadow", ["noshadow", "spot"])
@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("count", COUNTS, ids=_ids(COUNTS))
def test_sweep(benchmark, renderer, scenes, count, size, shadow, path):
    scene = clshade.load_scene(scenes[(count, size, shadow == "spot")])
    before = renderer.profile
    renderer.profile = dataclasses.replace(before, small_triangles=PATHS[path],
                                           small_min_density=0.0)
    try:
        renderer.render(scene)  # programs built, buffers sized
        benchmark(renderer.render, scene)
        stages = {s.name: round(s.ms, 3) for s in renderer.stages}
    finally:
        renderer.profile = before
    tris = sum(o.mesh.triangle_count for o in scene.objects)
    med = benchmark.stats.stats.median
    benchmark.extra_info.update(
        sweep={"triangles": tris, "size": f"{size[0]}x{size[1]}", "shadow": shadow,
               "path": path, "tris_per_s": tris / med}, stages_ms=stages)


@pytest.mark.parametrize("shadow", ["noshadow", "spot"])
@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("count", COUNTS, ids=_ids(COUNTS))
def test_sweep_pyrender(benchmark, scenes, count, size, shadow):
    python = _peer_python()
    if python is None:
        pytest.skip("no pyrender environment (bench/peers/README.md)")
    path = scenes[(count, size, shadow == "spot")]
    peer = Peer(python, size[0], size[1], path, "spot" if shadow == "spot" else "none")
    try:
        benchmark(peer.frame)
    finally:
        peer.close()
    tris = sum(o.mesh.triangle_count for o in clshade.load_scene(path).objects)
    benchmark.extra_info.update(
        sweep={"triangles": tris, "size": f"{size[0]}x{size[1]}", "shadow": shadow,
               "path": "pyrender", "tris_per_s": tris / benchmark.stats.stats.median},
        peer="pyrender", gl_renderer=peer.gl_renderer)


#: the counts timed alternating with pyrender: 1 M (the CPU target's scene), or the quick run's
ALTERNATING = [c for c in COUNTS if c == 1_000_000] or COUNTS[:1]


@pytest.mark.parametrize("count", ALTERNATING, ids=_ids(ALTERNATING))
def test_sweep_alternating(benchmark, renderer, scenes, count):
    """The target's ratio on a noisy machine: at the first size, with the shadowed spot,
    pyrender's frame and clshade's (the device's own path) timed in turn, round after round,
    so both see the same moments of the machine; each round's pair is one benchmark round,
    the two renderers' own times in extra_info."""
    python = _peer_python()
    if python is None:
        pytest.skip("no pyrender environment (bench/peers/README.md)")
    size = SIZES[0]
    path = scenes[(count, size, True)]
    scene = clshade.load_scene(path)
    peer = Peer(python, size[0], size[1], path, "spot")
    try:
        stats = alternate(benchmark, peer, lambda: renderer.render(scene),
                          3 if acc.QUICK else 15)
    finally:
        peer.close()
    tris = sum(o.mesh.triangle_count for o in scene.objects)
    benchmark.extra_info.update(
        peer="pyrender vs clshade, alternating", gl_renderer=peer.gl_renderer,
        alternating={"triangles": tris, "size": f"{size[0]}x{size[1]}", "shadow": "spot"},
        times=stats,
        ratio_median=round(stats["pyrender"]["median_ms"] / stats["clshade"]["median_ms"], 2))


@pytest.mark.parametrize("count", ALTERNATING, ids=_ids(ALTERNATING))
def test_sweep_clip_test(benchmark, renderer, scenes, count):
    """What the host's clip test buys a device whose slot passes read their counts back (a
    CPU): at the first size, with the shadowed spot, the frame with the profile's
    clip_test_min (only the objects that may need clipping counted) and with every triangle
    counted, timed in turn, round after round; the two frames' own times in extra_info."""
    size = SIZES[0]
    scene = clshade.load_scene(scenes[(count, size, True)])
    test, every = renderer.profile, dataclasses.replace(renderer.profile, clip_test_min=2**62)

    def frame(profile):
        renderer.profile = profile
        renderer.render(scene)

    try:
        stats = in_turn(benchmark, {"clip test": lambda: frame(test),
                                    "every triangle counted": lambda: frame(every)},
                        3 if acc.QUICK else 15)
    finally:
        renderer.profile = test
    tris = sum(o.mesh.triangle_count for o in scene.objects)
    benchmark.extra_info.update(
        clip_test={"triangles": tris, "size": f"{size[0]}x{size[1]}", "shadow": "spot"},
        times=stats)


def test_sweep_scene_holds_the_count():
    for count in COUNTS:
        s = segments_for(count)
        assert abs(GRID ** 2 * s * s - count) / count < 0.1
