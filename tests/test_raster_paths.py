"""Every raster path gives the same bytes: small triangles drawn by 64-bit atomics
(raster_small.cl, DeviceProfile.small_triangles) against the binned tile path, on the fill
rule's numpy reference for any triangles, on closed meshes (no cracks), a million triangles
in one tile, and whole frames of every bundled scene with their shadow maps."""

import dataclasses

import numpy as np
import pytest
import reference as ref
from hypothesis import given
from hypothesis import strategies as st
from test_properties import MESHES, PROPS, H, W, clip_from_subpixel, triangle_sets

import clshade
from clshade.paths import scene_dir

SIDES = (2, 16, 64)


@pytest.fixture(scope="module")
def small():
    """Renderers whose small-triangle class is each of SIDES; at 2 and 64 their shadow maps
    draw small triangles from their sources (setup.cl's count_walk_small, a GPU's way),
    at 16 from their records (raster_small_depth, a CPU's)."""
    out = {}
    for side in SIDES:
        r = clshade.Renderer()
        r.profile = dataclasses.replace(r.profile, small_triangles=side, small_min_density=0.0,
                                        small_from_source=side != 16)
        out[side] = r
    return out


@pytest.fixture(scope="module")
def tiles():
    """A renderer that bins every triangle and counts its records exactly (the reference
    path; the others reserve a record slot a triangle, the CPU's default)."""
    r = clshade.Renderer()
    r.profile = dataclasses.replace(r.profile, small_triangles=0, setup_slots=0)
    return r


@PROPS
@given(triangle_sets())
def test_any_triangles_match_the_reference_on_every_path(small, tris):
    n = len(tris)
    depth = (np.arange(n) + 1) / (n + 1)
    sx = np.array([[v[0] for v in t] for t in tris])
    sy = np.array([[v[1] for v in t] for t in tris])
    clip = np.concatenate([clip_from_subpixel(sx[i], sy[i], depth[i]) for i in range(n)])
    s = ref.snap(clip, W, H)
    owner = np.full((H, W), -1)
    for i in range(n):
        owner[ref.coverage(s[3 * i:3 * i + 3], W, H)] = i
    for side, r in small.items():
        ids, _ = r.rasterize(clip, np.arange(3 * n).reshape(n, 3), W, H)
        assert np.array_equal(ids, owner), f"side {side}: {(ids != owner).sum()} pixels differ"


def test_equal_depths_keep_the_lowest_index(small, tiles):
    """Coincident triangles at one depth: the lowest triangle wins on every path."""
    rng = np.random.default_rng(2)
    n = 400
    sx = rng.integers(0, W * 256, (n, 3))
    sy = rng.integers(0, H * 256, (n, 3))
    clip = np.concatenate([clip_from_subpixel(sx[i], sy[i], 0.5) for i in range(n)])
    tris = np.arange(3 * n).reshape(n, 3)
    want = tiles.rasterize(clip, tris, W, H)
    for side, r in small.items():
        got = r.rasterize(clip, tris, W, H)
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1]), side


@PROPS
@given(st.sampled_from(sorted(MESHES)), st.integers(8, 160), st.floats(1.6, 6.0))
def test_closed_meshes_have_no_cracks_with_small_triangles(small, name, w, dist):
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=w, height=max(8, w * 3 // 4)),
        camera=clshade.Camera(position=(0.2, 0.5, dist), target=(0, 0, 0), fov=50),
        objects=[clshade.Object(mesh=MESHES[name], rotate=(20.0, 30.0, 0.0))])
    r = small[16]
    front = r.gbuffer(scene, cull="back").object >= 0
    back = r.gbuffer(scene, cull="front").object >= 0
    assert np.array_equal(front, back), f"{(front != back).sum()} pixels crack"


def test_a_hundred_thousand_triangles_in_one_tile(small, tiles):
    """The atomics' worst case: every small triangle over the same 64 pixels."""
    rng = np.random.default_rng(5)
    n, w, h = 100_000, 32, 16
    s = rng.integers(0, 8 * 256, (n, 3, 2))
    depth = (rng.permutation(n) + 0.5) / n * 0.9 + 0.05
    x = 2.0 * s[..., 0] / (w * 256) - 1.0
    y = 1.0 - 2.0 * s[..., 1] / (h * 256)
    clip = np.stack([x, y, np.broadcast_to(depth[:, None], x.shape), np.ones_like(x)], -1)
    clip = clip.reshape(-1, 4).astype(np.float32)
    tris = np.arange(3 * n).reshape(n, 3)
    want = tiles.rasterize(clip, tris, w, h)
    got = small[16].rasterize(clip, tris, w, h)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


SCENES = ["demo", "shadows", "motion", "wave", "toon"]


@pytest.mark.parametrize("name", SCENES)
def test_every_bundled_scene_renders_the_same_bytes_with_small_triangles(small, tiles, name):
    s = clshade.load_scene(scene_dir() / f"{name}.toml")
    kw = dict(width=160, height=96)
    want = tiles.render_frame(s, want_gbuffer=True, want_shadow_maps=True, **kw)
    assert not any(e == "raster_small" for _, _, e, _ in want.launches)
    for side in (2, 64):
        got = small[side].render_frame(s, want_gbuffer=True, want_shadow_maps=True, **kw)
        assert any(e == "raster_small" for _, _, e, _ in got.launches), "not taken"
        if got.shadow_maps:  # small shadow-map triangles drawn from their sources
            assert any(e == "count_walk_small" for _, _, e, _ in got.launches), side
        assert np.array_equal(got.image, want.image), side
        assert np.array_equal(got.gbuffer.triangle, want.gbuffer.triangle), side
        for a, b in zip(got.shadow_maps, want.shadow_maps, strict=True):
            assert np.array_equal(a.depth, b.depth), side
    if want.shadow_maps:  # ... and at 16 from their records alone
        got = small[16].render_frame(s, want_shadow_maps=True, **kw)
        entries = {e for _, _, e, _ in got.launches}
        assert "count_walk_small" not in entries, entries
        for a, b in zip(got.shadow_maps, want.shadow_maps, strict=True):
            assert np.array_equal(a.depth, b.depth)


@pytest.mark.parametrize("name", ["demo", "shadows"])
def test_a_record_slot_a_triangle_renders_the_same_bytes(tiles, name):
    """setup.cl's count_slots / setup_slots (a slot for every unclipped triangle, empty where
    it makes no record) against the exact count: the same image, triangles and shadow maps;
    a pass of more triangles than the profile's setup_slots counts exactly.  (Slots are for
    counts read back: device_counts off, as on a CPU, on any device.)"""
    s = clshade.load_scene(scene_dir() / f"{name}.toml")
    kw = dict(width=160, height=96)
    want = tiles.render_frame(s, want_gbuffer=True, want_shadow_maps=True, **kw)
    r = clshade.Renderer()
    read_back = dataclasses.replace(tiles.profile, device_counts=False)
    r.profile = dataclasses.replace(read_back, setup_slots=10**9)
    got = r.render_frame(s, want_gbuffer=True, want_shadow_maps=True, **kw)
    ran = {e for _, _, e, _ in got.launches}
    assert {"count_slots", "setup_slots"} <= ran and "setup_triangles" not in ran
    assert "setup_slots" not in {e for _, _, e, _ in want.launches}
    assert np.array_equal(got.image, want.image)
    assert np.array_equal(got.gbuffer.triangle, want.gbuffer.triangle)
    assert np.array_equal(got.gbuffer.depth, want.gbuffer.depth)
    for a, b in zip(got.shadow_maps, want.shadow_maps, strict=True):
        assert np.array_equal(a.depth, b.depth)
    ntris = sum(o.mesh.triangle_count for o in s.objects)
    r.profile = dataclasses.replace(read_back, setup_slots=ntris - 1)  # one too many
    assert "setup_triangles" in {e for _, _, e, _ in r.render_frame(s, **kw).launches}
    assert r.plan(s, **kw)[1].entry == ("count_triangles", "setup_triangles")
    r.profile = dataclasses.replace(read_back, setup_slots=ntris)
    assert r.plan(s, **kw)[1].entry == ("count_slots", "setup_slots")


def test_the_cpu_takes_the_small_path_where_a_pass_is_dense(tiles):
    """DeviceProfile.small_min_density: a pass of at least that many triangles a sample
    takes the small path; sparser ones bin everything."""
    from clshade.raster.rasterizer import small_class

    p = dataclasses.replace(tiles.profile, small_triangles=16, small_min_density=0.2,
                            small_from_source=False)
    assert small_class(p, 20_000, 100_000) == 16
    assert small_class(p, 19_999, 100_000) == 0
    assert small_class(p, 20_000, 100_000, masked=True) == 0
    assert small_class(dataclasses.replace(p, small_triangles=0), 10**6, 1) == 0
    # --explain names where a shadow map's small triangles come from
    from clshade.raster.rasterizer import path_note

    src = dataclasses.replace(p, small_from_source=True)
    assert "count_walk_small" in path_note(src, 20_000, 100_000, depth_only=True)
    assert "(raster_small.cl)" in path_note(src, 20_000, 100_000)
    assert "(raster_small.cl)" in path_note(p, 20_000, 100_000, depth_only=True)


def test_forcing_a_path_from_the_command_line(tmp_path, capsys):
    """--raster-path binned / small:N / auto: the same image, and --explain says which path
    each pass took and why; a nonsense path is one line."""
    from PIL import Image

    from clshade.apps.cli import main

    images, notes = {}, {}
    for path in ("auto", "binned", "small:4", "small"):
        out = tmp_path / f"{path.replace(':', '_')}.png"
        assert main(["render", "demo", "--size", "96x54", "--raster-path", path, "--explain",
                     "-o", str(out)]) == 0
        images[path] = np.asarray(Image.open(out))
        notes[path] = capsys.readouterr().out
    for path in images:
        assert np.array_equal(images[path], images["auto"]), path
    assert "all binned (the profile's small_triangles is 0)" in notes["binned"]
    assert "boxes under 4x4 px by atomics" in notes["small:4"]
    assert "boxes under 16x16 px by atomics" in notes["small"]
    assert main(["render", "demo", "--raster-path", "small:99", "-o",
                 str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("clshade: --raster-path: expected auto")
    assert not (tmp_path / "x.png").exists()


def test_the_hosts_clip_test_passes_only_boxes_the_device_does_not_clip():
    """clipfree.clip_free: every box it passes has no point that the device's float32
    transform (modelview rounded to float32, then the projection) puts beyond the near
    plane or the guard band -- checked on the corners and thousands of points inside, for
    random cameras, objects and boxes; and it passes boxes well inside, fails boxes that
    cross a plane, lie behind the camera or hold NaN."""
    from clshade import mathutil as mu
    from clshade.raster.clipfree import GUARD_BAND, clip_free

    rng = np.random.default_rng(7)
    passed = failed = 0
    for _ in range(300):
        eye = rng.normal(size=3) * 5
        view = mu.look_at(eye, eye + rng.normal(size=3), np.array([0.0, 1.0, 0.0]))
        proj = mu.perspective(rng.uniform(20, 100), rng.uniform(0.5, 2.5), 10 ** rng.uniform(-3, 0),
                              100.0)
        model = np.eye(4)
        model[:3, :3] = mu.rotate_xyz(rng.uniform(0, 360, 3))[:3, :3] * rng.uniform(0.1, 3)
        model[:3, 3] = eye + rng.normal(size=3) * 4
        lo = rng.normal(size=3)
        box = np.stack([lo, lo + rng.uniform(0.01, 3, 3)])
        mv = view @ model
        if not clip_free(proj, mv[None], box[None])[0]:
            failed += 1
            continue
        passed += 1
        pts = np.concatenate([box[np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)]),
                                  (0, 1, 2)],
                              rng.uniform(box[0], box[1], (4000, 3))]).astype(np.float32)
        p4 = np.concatenate([pts, np.ones((len(pts), 1), np.float32)], axis=1)
        e = p4 @ mv.astype(np.float32).T
        e[:, 3] = 1.0
        c = e @ proj.astype(np.float32).T
        x, y, z, w = c.T
        assert ((w - z >= 0) & (GUARD_BAND * w - np.abs(x) >= 0)
                & (GUARD_BAND * w - np.abs(y) >= 0)).all()
    assert passed > 30 and failed > 30, (passed, failed)
    # in front, within the view: passed; through the near plane, behind, NaN: not
    proj = mu.perspective(60.0, 1.5, 0.1, 100.0)
    mv = np.eye(4)
    boxes = np.array([[[-1, -1, -6], [1, 1, -4]], [[-1, -1, -1], [1, 1, 1]],
                      [[-1, -1, 4], [1, 1, 6]], [[30, -1, -6], [32, 1, -4]],
                      [[np.nan, -1, -6], [1, 1, -4]]], float)
    assert clip_free(proj, np.repeat(mv[None], 5, 0), boxes).tolist() == [
        True, False, False, False, False]


MIXED_CLIPS = """
[render]
width = 160
height = 96
shadow_map_size = 256
[camera]
position = [0.0, 1.5, 4.0]
target = [0.0, 0.6, 0.0]
[[lights]]
type = "spot"
position = [1.5, 5.0, 2.0]
direction = [-0.3, -1.0, -0.4]
outer_cone = 40.0
shadows = true
[[objects]]
mesh = { type = "sphere", radius = 0.5, segments = 24, rings = 12 }
translate = [-1.0, 0.5, 0.0]
[[objects]]
name = "ground: outside the guard band"
mesh = { type = "plane", size = 60.0, subdivisions = 4 }
[[objects]]
name = "no shadow"
mesh = { type = "torus", major_radius = 0.4, minor_radius = 0.15 }
translate = [0.8, 0.6, 0.3]
cast_shadows = false
[[objects]]
name = "through the near plane"
mesh = { type = "cylinder", radius = 0.3, height = 3.0 }
translate = [0.7, 1.0, 4.0]
[[objects]]
mesh = { type = "sphere", radius = 0.4, segments = 24, rings = 12 }
translate = [0.2, 0.4, -1.0]
"""


def test_objects_the_host_proves_unclipped_take_their_slots_uncounted(tiles, tmp_path):
    """A slot pass counts only the objects whose bounds may need clipping (a ground beyond
    the guard band, a post through the near plane) and gives every other triangle its slot
    by slot_offsets: the same image, triangles and shadow maps as the exact count, with a
    caster left out of the shadow pass's list; a pass that is all clipped counts every
    triangle, one with nothing clipped counts none."""
    p = tmp_path / "mixed.toml"
    p.write_text(MIXED_CLIPS)
    s = clshade.load_scene(p)
    kw = dict(want_gbuffer=True, want_shadow_maps=True)
    want = tiles.render_frame(s, **kw)
    r = clshade.Renderer()
    r.profile = dataclasses.replace(tiles.profile, device_counts=False, setup_slots=10**9,
                                    clip_test_min=0)
    got = r.render_frame(s, **kw)
    ran = [(pas, e) for pas, _, e, _ in got.launches]
    for pas in ("setup", "shadow[0]"):
        assert (pas, "count_slots") in ran and (pas, "slot_offsets") in ran, ran
    assert np.array_equal(got.image, want.image)
    assert np.array_equal(got.gbuffer.triangle, want.gbuffer.triangle)
    assert np.array_equal(got.gbuffer.depth, want.gbuffer.depth)
    for a, b in zip(got.shadow_maps, want.shadow_maps, strict=True):
        assert np.array_equal(a.depth, b.depth)
    # the ground alone: all clipped, every triangle counted; the spheres alone: none
    ground = dataclasses.replace(s, objects=[s.objects[1]])
    entries = [e for _, _, e, _ in r.render_frame(ground).launches]
    assert "count_slots" in entries and "slot_offsets" not in entries
    spheres = dataclasses.replace(s, objects=[s.objects[0], s.objects[4]])
    entries = [e for _, _, e, _ in r.render_frame(spheres).launches]
    assert "count_slots" not in entries and "slot_offsets" in entries
    assert np.array_equal(r.render(spheres), tiles.render(spheres))
    # DeviceProfile.clip_test_min: a pass that would leave fewer uncounted counts them all
    r.profile = dataclasses.replace(r.profile, clip_test_min=s.objects[0].mesh.triangle_count
                                    + s.objects[4].mesh.triangle_count + 1)
    entries = [e for _, _, e, _ in r.render_frame(spheres).launches]
    assert "count_slots" in entries and "slot_offsets" not in entries


def test_a_vertex_shader_has_every_triangle_counted(tiles):
    """The host cannot bound what a vertex shader does to the vertices: with one, a slot
    pass counts every triangle (no slot_offsets), says so in --explain, and renders the
    exact count's bytes."""
    s = clshade.load_scene(scene_dir() / "wave.toml")
    kw = dict(width=96, height=54)
    r = clshade.Renderer()
    r.profile = dataclasses.replace(tiles.profile, device_counts=False, setup_slots=10**9,
                                    clip_test_min=0)
    f = r.render_frame(s, **kw)
    entries = [e for _, _, e, _ in f.launches]
    assert "count_slots" in entries and "slot_offsets" not in entries
    assert "every triangle counted (a vertex shader" in str(r.plan(s, **kw)[1])
    assert np.array_equal(f.image, tiles.render(s, **kw))


def test_the_small_keys_are_cleared_once_then_by_their_merge(tiles):
    """merge_small clears each key it reads, so a renderer's later passes launch no
    clear_keys until their samples reach past the cleared ones (a larger frame), and each
    frame gives a fresh renderer's bytes (and the binned path's), whatever came before."""
    r = clshade.Renderer()
    r.profile = dataclasses.replace(r.profile, small_triangles=16, small_min_density=0.0)
    s = clshade.load_scene(scene_dir() / "motion.toml")
    for (w, h), clears in (((96, 64), True), ((96, 64), False), ((64, 40), False),
                           ((160, 96), True), ((96, 64), False)):
        f = r.render_frame(s, width=w, height=h, time=0.1 * w / 96)
        entries = [e for _, _, e, _ in f.launches]
        assert "raster_small" in entries
        assert ("clear_keys" in entries) == clears, (w, h)
        fresh = clshade.Renderer()
        fresh.profile = r.profile
        assert np.array_equal(f.image, fresh.render(s, width=w, height=h, time=0.1 * w / 96))
        assert np.array_equal(f.image, tiles.render(s, width=w, height=h, time=0.1 * w / 96))


def _depth_only(r, clip, tris, w, h):
    """A depth-only pass (a shadow map's) of clip-space triangles on renderer r: the depth
    bits, as uint32."""
    from clshade.frame.context import Encoder
    from clshade.raster.rasterizer import RasterJob, small_class

    pool = r.buffers
    t4 = np.zeros((len(tris), 4), np.uint32)
    t4[:, :3] = tris
    r.geometry.invalidate()
    job = RasterJob(pool.upload("clip", clip), pool.upload("tris", t4), "tris", len(tris), w, h,
                    "none", r.profile.shadow_tile_size, depth_only=True,
                    small=small_class(r.profile, len(tris), w * h))
    enc = Encoder(r.gpu, pool, r.profile)
    enc.begin("depth")
    r.rasterizer.draw(enc, job)
    return pool.read(job.depth(pool), np.uint32, w * h), {e for _, _, e, _ in enc.log}


def test_a_depth_only_pass_draws_the_same_bits_on_every_path(small, tiles):
    """Shadow-map passes: small triangles drawn as they are counted into a cleared map that
    the fine raster merges into (count_walk_small, DEPTH_MERGE), against small records drawn
    after the fine raster writes every sample (raster_small_depth): the same bits, -0.0 and
    +0.0 included (the atomics keep +0.0); against every triangle binned the same depths
    (the fine raster alone keeps the first of equal depths, so a zero may differ in sign).
    Big triangles at -0.0, +0.0 and between, small ones over them at the same depths, small
    ones through the near plane (clipped: records on both paths), beyond the far plane, and
    samples nothing covers."""
    rng = np.random.default_rng(11)
    w, h = 96, 64
    big = rng.integers(-40 * 256, 130 * 256, (6, 3, 2))
    zb = np.array([-0.0, 0.0, 0.3, 0.6, -0.0, 0.45], np.float32)
    n = 3000
    at = rng.integers(0, (w - 6) * 256, (n, 1, 2)) * np.array([1, h / w])
    sm = (at + rng.integers(0, 6 * 256, (n, 3, 2))).astype(np.int64)
    zs = rng.choice(np.array([-0.0, 0.0, 0.3, 0.6, 0.2, 0.8, -0.2], np.float32), n)
    pts = np.concatenate([big, sm])
    z = np.repeat(np.concatenate([zb, zs]), 3).astype(np.float32)
    sx, sy = pts[..., 0].ravel(), pts[..., 1].ravel()  # (1/256 px of the w x h map)
    clip = np.stack([2.0 * sx / (w * 256) - 1.0, 1.0 - 2.0 * sy / (h * 256), z,
                     np.ones_like(z)], 1).astype(np.float32)
    clip[3 * len(big):3 * len(big) + 90:3, 2] = 1.6  # through the near plane: clipped
    clip[-1200:, :2] *= 0.25  # 400 in the middle of the map, for more overlap
    tris = np.arange(len(clip)).reshape(-1, 3)
    want, _ = _depth_only(tiles, clip, tris, w, h)
    records, ran = _depth_only(small[16], clip, tris, w, h)
    assert "raster_small_depth" in ran and "count_walk_small" not in ran
    r = clshade.Renderer()  # the same size class as small[16], from the sources
    r.profile = dataclasses.replace(small[16].profile, small_from_source=True)
    source, ran = _depth_only(r, clip, tris, w, h)
    assert "count_walk_small" in ran and "raster_small_depth" in ran
    np.testing.assert_array_equal(source, records)
    for side in (2, 64):
        got, ran = _depth_only(small[side], clip, tris, w, h)
        assert "count_walk_small" in ran, side
        np.testing.assert_array_equal(got.view(np.float32), want.view(np.float32))
    d = records.view(np.float32)
    assert (records == 0).any() and (want == 0x80000000).any()  # both zeros, ...
    assert ((records == 0) & (want == 0x80000000)).any()  # ... and one over the other
    assert (d == -1.0).any() and (d > 0).mean() > 0.3
