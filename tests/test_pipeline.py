"""Invariants of the pipeline: determinism, memory, specialisation, the stage list."""

import dataclasses
import gc
import resource
from pathlib import Path

import numpy as np
import pytest

import clshade
from clshade.apps.cli import main

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "scenes" / "demo.toml"


def test_render_twice_gives_identical_bytes(renderer):
    scene = clshade.load_scene(SCENE)
    a = renderer.render(scene, width=200, height=120)
    b = renderer.render(scene, width=200, height=120)
    assert a.tobytes() == b.tobytes()
    fresh = clshade.Renderer().render(scene, width=200, height=120)
    assert fresh.tobytes() == a.tobytes()


def test_render_into_a_host_array(renderer):
    """render(out=...) reads the image into the caller's array, page-locked or not, and
    returns it; the bytes are those of a plain render, also for the sub-frame reference."""
    scene = clshade.load_scene(SCENE)
    kw = dict(width=160, height=90)
    want = renderer.render(scene, **kw)
    pinned = renderer.host_array((90, 160, 3))
    assert renderer.render(scene, out=pinned, **kw) is pinned
    assert np.array_equal(pinned, want)
    plain = np.zeros((90, 160, 3), np.uint8)
    ref = dict(kw, motion_blur=2, motion_blur_method="reference")
    assert renderer.render(scene, out=plain, **ref) is plain
    assert np.array_equal(plain, renderer.render(scene, **ref))
    for bad in (np.zeros((90, 160, 3), np.float32), np.zeros((90, 161, 3), np.uint8),
                np.zeros((90, 160, 3), np.uint8)[:, ::-1], [[0]]):
        with pytest.raises(ValueError, match=r"out must be a writeable C-contiguous \(90, 160"):
            renderer.render(scene, out=bad, **kw)


def _rss_kib() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() // 1024


def test_500_frames_do_not_grow_memory(renderer):
    scene = clshade.load_scene(SCENE)
    other = clshade.Scene(camera=scene.camera, lights=scene.lights[:1],
                          objects=scene.objects[:2])
    for _ in range(20):  # warm up: programs built, buffers at their size
        renderer.render(scene, width=64, height=36, supersample=1)
        renderer.render(other, width=64, height=36, supersample=1)
    before = _rss_kib()
    for _ in range(250):
        renderer.render(scene, width=64, height=36, supersample=1)
        renderer.render(other, width=64, height=36, supersample=1)
    grown = _rss_kib() - before
    assert grown < 4 * 1024, f"grew {grown} KiB"


def test_one_light_scene_builds_a_one_light_kernel(renderer):
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=32, height=32),
        lights=[clshade.Light(type="spot", position=(0, 3, 0), direction=(0, -1, 0))],
        objects=[clshade.Object(mesh=clshade.sphere())])
    renderer.render(scene)
    shade = next(s for s in renderer.stages if s.name == "shade")
    assert shade.defines["NUM_LIGHTS"] == 1
    assert shade.defines["LIGHT_KINDS"] == "0x2UL"  # one spot light
    assert "1 light(s): spot" in shade.detail


def test_kernels_are_fetched_by_their_defines_whatever_the_dict(renderer):
    """GpuContext.kernel looks a kernel up by its defines dict's identity first: a dict
    changed after a fetch, or a new dict of the same defines, must still get the kernel
    built for what the defines say."""
    import gc

    gpu = renderer.gpu
    d = {}
    plain = gpu.kernel("raster.cl", "clear_counts", d)
    d["TILE_SIZE"] = 16
    wide = gpu.kernel("raster.cl", "clear_counts", d)
    assert wide is not plain
    assert gpu.kernel("raster.cl", "clear_counts", {"TILE_SIZE": 16}) is wide
    assert gpu.kernel("raster.cl", "clear_counts", None) is plain
    del d
    gc.collect()
    for _ in range(200):  # a new dict that may take the freed one's id
        assert gpu.kernel("raster.cl", "clear_counts", {"TILE_SIZE": 4}) is not wide


def test_zero_terms_are_compiled_out(renderer):
    mat = clshade.Material(specular=(0, 0, 0))
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=16, height=16), ambient=(0, 0, 0),
        lights=[clshade.Light(type="directional")],
        objects=[clshade.Object(mesh=clshade.sphere(), material=mat)])
    stages = renderer.plan(scene)
    shade = next(s for s in stages if s.name == "shade")
    assert shade.defines["TERMS"] == 2  # diffuse only: no ambient light, no specular
    # a light with no colour at all is not compiled in
    dark = clshade.Scene(lights=[clshade.Light(diffuse=(0, 0, 0), specular=(0, 0, 0))],
                         objects=scene.objects)
    assert next(s for s in renderer.plan(dark) if s.name == "shade").defines["NUM_LIGHTS"] == 0


def test_gouraud_and_flat_light_after_the_shadows_and_skip_the_pixel_stage(renderer):
    """Per-vertex and per-face lighting read the shadow maps, so they run after the shadow
    passes and before the G-buffer that carries their colours; no per-pixel pass."""
    scene = clshade.load_scene(SCENE)
    for mode, entry in (("gouraud", "light_vertices"), ("flat", "light_faces")):
        stages = renderer.plan(scene, shading=mode)
        names = [s.name for s in stages]
        last_shadow = max(i for i, n in enumerate(names) if n.startswith("shadow["))
        assert "shade" not in names
        assert last_shadow < names.index("light") < names.index("gbuffer")
        assert stages[names.index("light")].entry == (entry,)


def test_eight_lights_and_more(renderer):
    lights = [clshade.Light(type=("point", "spot", "directional")[i % 3],
                            position=(np.cos(i), 3.0, np.sin(i)), direction=(0, -1, 0.1 * i),
                            diffuse=(0.1, 0.1, 0.1), specular=(0.05, 0.05, 0.05))
              for i in range(12)]
    scene = clshade.Scene(render=clshade.RenderSettings(width=48, height=32), lights=lights,
                          objects=[clshade.Object(mesh=clshade.sphere())])
    img = renderer.render(scene)
    shade = next(s for s in renderer.stages if s.name == "shade")
    assert img.max() > 0 and shade.defines["NUM_LIGHTS"] == 12
    with pytest.raises(clshade.SceneError, match="at most 32 lights"):
        clshade.Scene(lights=[clshade.Light()] * 33)


def test_gbuffer_is_consistent_with_the_camera(renderer):
    scene = clshade.load_scene(SCENE)
    g = renderer.gbuffer(scene, width=160, height=90, supersample=1)
    hit = g.object >= 0
    assert hit.mean() > 0.5
    # depth is the reversed-Z projection of the eye position
    cam = scene.camera
    z = -g.position[hit][:, 2].astype(float)
    want = (cam.near * cam.far / z - cam.near) / (cam.far - cam.near)
    np.testing.assert_allclose(g.depth[hit], want, rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(g.normal[hit], axis=-1), 1, atol=1e-5)
    assert (g.depth[~hit] == 0).all() and (g.triangle[~hit] == -1).all()


def test_cli_renders_the_demo_and_explains(tmp_path, capsys):
    out = tmp_path / "demo.png"
    assert main(["render", "-o", str(out), "--size", "96x54", "--explain"]) == 0
    text = capsys.readouterr().out
    from PIL import Image

    img = np.asarray(Image.open(out))
    assert img.shape == (54, 96, 3) and img.std() > 10
    for name in ("vertex", "setup", "bin", "raster", "gbuffer", "shade", "resolve", "total"):
        assert name in text
    assert "2 light(s): spot, directional" in text


def test_info_lists_the_device_it_picks(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "clshade uses device" in out and "compute units" in out and "fp64" in out


def test_device_selection_by_index_and_name():
    from clshade.gpu.device import pick_device

    first = pick_device("0")
    assert pick_device(first.device.name.split()[0]).index == first.index
    assert pick_device("0:0").index == first.index


def test_a_new_mesh_is_never_mistaken_for_a_freed_one(renderer):
    """The geometry upload is cached per set of meshes; a new mesh that happens to get a freed
    mesh's id() must still be uploaded (it once was not, and rendered the old geometry)."""
    def tri(x):
        return clshade.Mesh(np.array([[x - 0.5, -0.5, 0.0], [x + 0.5, -0.5, 0.0],
                                      [x, 0.5, 0.0]]), np.tile([0.0, 0.0, 1.0], (3, 1)),
                            [[0, 1, 2]])

    def coverage_x(mesh):
        scene = clshade.Scene(render=clshade.RenderSettings(width=64, height=32),
                              camera=clshade.Camera(position=(0, 0, 3)),
                              objects=[clshade.Object(mesh=mesh)])
        g = renderer.gbuffer(scene)
        return np.nonzero(g.object == 0)[1].mean()

    old = tri(-1.0)
    freed = id(old)
    assert coverage_x(old) < 28
    del old
    gc.collect()
    for _ in range(5000):  # CPython soon hands the freed id to a new object of the same size
        new = tri(1.0)
        if id(new) == freed:
            break
    assert coverage_x(new) > 36


@pytest.mark.parametrize("kw", [dict(shadow_filter="pcf:4"),
                                dict(shadow_filter="pcss:8", srgb=True),
                                dict(shadow_filter="hard", shading="blinn"),
                                dict(shading="specular", background=(0.3, 0.2, 0.1))],
                         ids=["pcf4", "pcss-srgb", "hard-blinn", "specular"])
def test_direct_shading_gives_the_g_buffer_paths_bytes(renderer, kw):
    """shade_visible (no G-buffer) against build_gbuffer + shade_pixels + resolve."""
    scene = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    kw = dict(width=200, height=120, supersample=1, **kw)
    try:
        renderer.direct_shading = True
        a = renderer.render(scene, **kw)
        direct = [s.name for s in renderer.stages]
        renderer.direct_shading = False
        b = renderer.render(scene, **kw)
        full = [s.name for s in renderer.stages]
    finally:
        renderer.direct_shading = True
    assert direct[-1] == "shade" and "gbuffer" not in direct and "resolve" not in direct
    assert full[-2:] == ["shade", "resolve"] and "gbuffer" in full  # (a GPU: shadows after it)
    assert a.std() > 10  # a picture, not a blank
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("supersample", [1, 2], ids=["shade_visible", "build_gbuffer"])
def test_prefetching_ahead_changes_no_byte(renderer, supersample):
    """surface.h's prefetches (DeviceProfile.prefetch_ahead) are hints: the same image with
    none, with a distance of one and with one past the frame's last pixel."""
    import dataclasses

    scene = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    kw = dict(width=96, height=54, supersample=supersample, shadow_filter="pcf:4")
    kernel = "shade_visible" if supersample == 1 else "build_gbuffer"
    saved, images = renderer.profile, []
    try:
        for ahead in (0, 1, 4, 96 * 54 * 4):
            renderer.profile = dataclasses.replace(saved, prefetch_ahead=ahead)
            f = renderer.render_frame(scene, want_linear=False, **kw)
            defines = [d for _, _, e, d in f.launches if e == kernel]
            assert defines and all((d or {}).get("PREFETCH_AHEAD", 0) == ahead
                                   for d in defines)
            images.append(f.image)
    finally:
        renderer.profile = saved
    assert images[0].std() > 10
    for im in images[1:]:
        np.testing.assert_array_equal(im, images[0])


#: a profile's fields that put every shadow-map triangle under 16 px on the small path,
#: drawn as counted (setup.cl's count_walk_small)
SMALL_MAPS = dict(small_triangles=16, small_min_density=0.0, small_from_source=True)


def test_forced_inlining_and_vector_rows_change_no_byte(renderer, tmp_path):
    """clshade.h's CLSHADE_ALWAYS_INLINE (the shading's visible_surface, shade_point,
    shadow_visibility, ...) changes how the kernels compile, not what they compute; the
    fine raster's rows in 32-bit lanes (raster.cl's FINE_ROWS_32) give the values of 64-bit
    ones, and its 64-bit rows the same floats through doubles (FINE_F64, on x86); PCF's taps
    compared four at a time (shadow.h's PCF_ROWS_4) count as one at a time; the small
    triangles' walk in 32 bits (small.h's SMALL_ROWS_32) gives the values of the default
    64-bit one: the demo renders the same bytes, its shadow maps with them, through
    shade_visible and through the G-buffer, its shadow maps the same bits with every shadow
    triangle on the small path (drawn as counted, count_walk_small), and triangles of every
    size up to 3 screens the same ids and depth bits, in a process that forces nothing
    inline (CLSHADE_FORCED_INLINE=0, as under Oclgrind), keeps every row in 64 bits converted
    directly, compares each tap alone and walks small triangles in 32 bits."""
    import os
    import subprocess
    import sys

    from test_raster import EVERY_SIZE, every_size_triangles

    kw = dict(width=96, height=54, shadow_filter="pcf:4")
    clip, tris, _ = every_size_triangles()
    np.savez(tmp_path / "tris.npz", clip=clip, tris=tris)
    code = ("import sys, numpy as np, clshade\n"
            f"s = clshade.load_scene({str(ROOT / 'scenes' / 'demo.toml')!r})\n"
            "r = clshade.Renderer()\n"
            f"np.save(sys.argv[1], np.stack([r.render(s, supersample=ss, **{kw!r}) "
            "for ss in (1, 2)]))\n"
            "t = np.load(sys.argv[2])\n"
            f"ids, d = r.rasterize(t['clip'], t['tris'], *{EVERY_SIZE!r})\n"
            "np.savez(sys.argv[3], ids=ids, d=d)\n"
            "import dataclasses\n"
            f"r.profile = dataclasses.replace(r.profile, **{SMALL_MAPS!r})\n"
            f"f = r.render_frame(s, want_shadow_maps=True, **{kw!r})\n"
            "np.save(sys.argv[4], np.stack([m.depth for m in f.shadow_maps]))\n")
    env = dict(os.environ, CLSHADE_CL_OPTIONS="-DCLSHADE_FORCED_INLINE=0 -DFINE_ROWS_32=0 "
                                                "-DFINE_F64=0 -DPCF_ROWS_4=0 -DSMALL_ROWS_32=1")
    p = subprocess.run([sys.executable, "-c", code, str(tmp_path / "f.npy"),
                        str(tmp_path / "tris.npz"), str(tmp_path / "r.npz"),
                        str(tmp_path / "maps.npy")], env=env,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    scene = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    here = np.stack([renderer.render(scene, supersample=ss, **kw) for ss in (1, 2)])
    assert here.std() > 10
    np.testing.assert_array_equal(np.load(tmp_path / "f.npy"), here)
    ids, d = renderer.rasterize(clip, tris, *EVERY_SIZE)
    there = np.load(tmp_path / "r.npz")
    assert (ids >= 0).mean() > 0.3
    np.testing.assert_array_equal(there["ids"], ids)
    np.testing.assert_array_equal(there["d"].view(np.uint32), d.view(np.uint32))
    saved = renderer.profile
    try:
        renderer.profile = dataclasses.replace(saved, **SMALL_MAPS)
        f = renderer.render_frame(scene, want_shadow_maps=True, **kw)
    finally:
        renderer.profile = saved
    assert "count_walk_small" in {e for _, _, e, _ in f.launches}
    maps = np.stack([m.depth for m in f.shadow_maps])
    assert (maps > 0).mean() > 0.1
    np.testing.assert_array_equal(np.load(tmp_path / "maps.npy").view(np.uint32),
                                  maps.view(np.uint32))


def test_direct_shading_only_where_nothing_reads_the_g_buffer(renderer):
    scene = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    kw = dict(width=64, height=36, supersample=1)
    names = lambda: [s.name for s in renderer.stages]  # noqa: E731
    assert "gbuffer" not in [s.name for s in renderer.plan(scene, **kw)]
    img = renderer.render(scene, **kw)
    assert "gbuffer" not in names()
    lin = renderer.render_float(scene, **kw)  # the float image: through the G-buffer
    assert "resolve" in names()
    np.testing.assert_array_equal(np.rint(lin * 255), img)
    renderer.gbuffer(scene, **kw)
    assert "gbuffer" in names()
    for other in (dict(supersample=2), dict(shading="gouraud")):
        renderer.render(scene, **dict(kw, **other))
        assert "gbuffer" in names()
    motion = clshade.load_scene(ROOT / "scenes" / "motion.toml")
    renderer.render(motion, **kw)
    assert "blur" in names() and "gbuffer" in names()


@pytest.mark.parametrize("read_queue", [False, True], ids=["one-queue", "read-queue"])
def test_frames_queued_ahead_are_the_frames_rendered_one_by_one(renderer, read_queue,
                                                                monkeypatch):
    """render_async: frame N + 1 queued before frame N's result, two host arrays in turn;
    the same bytes as render() frame by frame, and each frame's stages timed.  With the
    read queue (a GPU's default) each image is read on a second queue from two output
    buffers in turn, up to three frames in flight."""
    import collections

    monkeypatch.setattr(renderer, "async_readback", read_queue)
    scene = clshade.load_scene(ROOT / "scenes" / "motion.toml")
    kw = dict(width=96, height=54)
    times = [i / 24 for i in range(5)]
    want = [renderer.render(scene, time=t, **kw) for t in times]
    outs = [renderer.host_array((54, 96, 3)) for _ in range(3)]
    pending, got = collections.deque(), []
    for i, t in enumerate(times):
        pending.append(renderer.render_async(scene, out=outs[i % 3], time=t, **kw))
        if len(pending) == (3 if read_queue else 2):
            f = pending.popleft()
            got.append(f.result().copy())
            assert f.done() and renderer.stages is f.stages
            assert all(s.ms > 0 for s in f.stages if s.name != "vertex")
    got += [f.result().copy() for f in pending]
    assert len(got) == len(want)
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not (want[0] == want[-1]).all()  # the frames differ: something moves
    # sub-frame averaging is rendered at once; the 8-bit image is all a pending frame has
    ref = renderer.render_async(scene, motion_blur=4, motion_blur_method="reference", **kw)
    assert ref.done() and ref.result().shape == (54, 96, 3)
    with pytest.raises(ValueError, match="8-bit image alone"):
        renderer.render_frame(scene, want_gbuffer=True, wait=False)


def test_counted_passes_queue_the_frame_without_read_backs(renderer, monkeypatch):
    """device_counts (a GPU's default; forced here on the CPU): after a frame has sized the
    rasteriser's passes, the next frames queue every pass without reading a count back, and
    give the same bytes as the read-back path; a pass whose triangles do not fit (room
    shrunk to nothing) is noticed when the counts arrive and the frame is rendered again,
    for render() and render_async() alike."""
    scene = clshade.load_scene(ROOT / "scenes" / "motion.toml")
    kw = dict(width=160, height=90, shadow_filter="pcf:4", motion_blur=4)
    times = (0.0, 0.1, 0.2)
    want = [renderer.render(scene, time=t, **kw) for t in times]  # this device's defaults

    import clshade.raster.rasterizer as rasterizer

    monkeypatch.setattr(renderer, "profile", dataclasses.replace(
        renderer.profile, device_scan=True, device_counts=True, async_readback=True))
    renderer.rasterizer.capacity.clear()
    read_backs = []
    scan = rasterizer.exclusive_scan
    monkeypatch.setattr(rasterizer, "exclusive_scan",
                        lambda *a, **k: read_backs.append(1) or scan(*a, **k))
    got = []
    for t in times:
        read_backs.clear()
        got.append(renderer.render(scene, time=t, **kw))
        assert (len(read_backs) > 0) == (t == times[0])  # sized once, then counted
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)
    passes = len(renderer.rasterizer.capacity)
    assert passes == 2  # the shadowed spot light's map and the view

    def shrink():
        for key in renderer.rasterizer.capacity:
            renderer.rasterizer.capacity[key] = (1, 1)

    shrink()
    read_backs.clear()
    np.testing.assert_array_equal(renderer.render(scene, time=times[1], **kw), want[1])
    assert len(read_backs) == 2 * passes  # rendered again, sized by read-backs
    assert all(c[0] > 1 for c in renderer.rasterizer.capacity.values())  # and room learned again
    shrink()
    pending = [renderer.render_async(scene, time=t, **kw) for t in times]
    for p, w in zip(pending, want, strict=True):
        np.testing.assert_array_equal(p.result(), w)
        assert all(s.ms > 0 for s in p.stages if s.name != "vertex")


def test_scenes_in_turn_render_as_each_alone(renderer):
    """A frame's constants are views of one buffer, laid out again when the staged arrays
    change: scenes with other lights, shadow maps and objects in turn on one renderer give
    each scene's bytes from a fresh renderer (also after the buffer grows)."""
    scene = clshade.load_scene(SCENE)
    fewer = clshade.Scene(camera=scene.camera, lights=scene.lights[:1],
                          objects=scene.objects[:2])
    ball = clshade.sphere(0.05, 6, 3)
    more = dataclasses.replace(  # 600 objects' transforms: past the first 64 KiB
        scene, lights=[dataclasses.replace(lt, shadows=True) for lt in scene.lights] * 2,
        objects=[clshade.Object(mesh=ball, translate=(0.1 * (i % 30) - 1.5, 0.2,
                                                      0.1 * (i // 30) - 1.0))
                 for i in range(600)])
    kw = dict(width=64, height=36, supersample=1)
    want = [clshade.Renderer().render(s, **kw) for s in (scene, fewer, more)]
    r = clshade.Renderer()
    for _ in range(2):
        for s, img in zip((scene, fewer, more, fewer), want + want[1:2], strict=True):
            assert np.array_equal(r.render(s, **kw), img)
