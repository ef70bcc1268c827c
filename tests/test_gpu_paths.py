"""The paths clshade takes on a GPU, run here on the CPU device: prefix sums on the device
(scan.cl) against numpy's cumsum, and whole frames with the GPU's work splits against the
CPU's, byte for byte."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import clshade
from clshade.frame.context import Encoder
from clshade.raster.scan import exclusive_scan

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def r():
    return clshade.Renderer()


def _scan(r, counts, group, lookback):
    n = len(counts)
    profile = dataclasses.replace(r.profile, device_scan=True, scan_group=group,
                                  scan_lookback=lookback)
    enc = Encoder(r.gpu, r.buffers, profile)
    enc.begin("scan")
    buf = r.buffers.upload("scan_test_in", counts)
    out, total = exclusive_scan(enc, buf, n, "scan_test_out")
    return r.buffers.read(out, np.uint32, n), total, {e for _, _, e, _ in enc.log}


def _cumsum(counts):
    want = np.zeros(len(counts), np.uint64)
    np.cumsum(counts[:-1].astype(np.uint64), out=want[1:])
    return want.astype(np.uint32)  # offsets wrap as uint, as cumsum's


def test_the_hosts_scan_gives_the_devices_bytes(r):
    """The rasteriser's prefix sums on the host (numpy after a read-back, DeviceProfile
    .device_scan off, as under Oclgrind) and on the device: the same frames, on a scene
    with clipped triangles (the ground plane) and small ones."""
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    kw = dict(width=160, height=90, supersample=1, shadow_filter="pcf:2")
    host = clshade.Renderer()
    host.profile = dataclasses.replace(host.profile, device_scan=False)
    dev = clshade.Renderer()
    dev.profile = dataclasses.replace(dev.profile, device_scan=True)
    a, b = host.render_frame(s, **kw), dev.render_frame(s, **kw)
    assert not any(e.startswith("scan") for _, _, e, _ in a.launches)
    assert any(e.startswith("scan") for _, _, e, _ in b.launches)
    assert np.array_equal(a.image, b.image) and a.image.std() > 5


@pytest.mark.parametrize("lookback", [False, True], ids=["levels", "lookback"])
@pytest.mark.parametrize("group", [4, 256])
@pytest.mark.parametrize("n", [1, 5, 16, 17, 1023, 1024, 1025, 70_000])
def test_device_scan_is_numpy_cumsum(r, group, n, lookback):
    """Exclusive prefix sums over one, two and three levels of blocks (group 4: blocks of 16),
    or in one launch with decoupled look-back (70 000 counts in blocks of 16: 4375 blocks,
    each waiting on those before); totals past 2^32 are exact (64-bit block sums; 46 bits
    of them in the look-back's words)."""
    rng = np.random.default_rng(n)
    counts = rng.integers(0, 9, n).astype(np.uint32)
    if n == 70_000:
        counts[::7] = 0xFFFF_FFFF
    got, total, entries = _scan(r, counts, group, lookback)
    if lookback:
        assert entries in ({"scan_lookback"}, {"clear_lookback", "scan_lookback"})
    else:
        assert entries and entries <= {"scan_counts", "scan_sums", "add_offsets",
                                       "add_sum_offsets"}
    assert np.array_equal(got, _cumsum(counts))
    assert total == int(counts.astype(np.uint64).sum())


def test_lookback_scans_in_a_row_need_no_clearing(r):
    """The look-back's block words stay between scans, each scan's own by its epoch: scans
    of growing, shrinking and growing sizes in a row, across the epoch's wrap (where the
    words are cleared), each equal numpy's; the ticket is back at 0 after each."""
    from clshade.raster.scan import LOOKBACK_EPOCHS

    rng = np.random.default_rng(7)
    state = r.buffers.state.setdefault("scan_lookback", {"epoch": 0, "status": None,
                                                         "ticket": None})
    for i, n in enumerate([3000, 50, 20_000, 999, 20_000, 4096, 1]):
        if i == 3:
            _scan(r, np.ones(10, np.uint32), 4, True)
            state["epoch"] = LOOKBACK_EPOCHS - 1  # the next scan wraps
        counts = rng.integers(0, 1000, n).astype(np.uint32)
        got, total, _ = _scan(r, counts, 4, True)
        assert np.array_equal(got, _cumsum(counts)), n
        assert total == int(counts.astype(np.uint64).sum())
        assert r.buffers.read(r.buffers["scan_ticket"], np.uint32, 1)[0] == 0
    assert 1 <= state["epoch"] < 10


@pytest.mark.parametrize("direct,huge", [(0, 64), (2, 4), (16, 1024)])
def test_gpu_work_splits_render_the_same_bytes(r, direct, huge):
    """Device scan (at huge 1024 in a GPU's blocks of 4096, in one launch), binning one work-item a
    triangle up to ``direct`` tiles, the wider ones' tiles over 256 work-items (0: every
    triangle split) and those over ``huge`` tiles over every item of a launch, launches
    over triangles in work-groups of 64 (rounded up) and fine raster over one row per
    work-item give the image, G-buffer and velocities of the CPU's paths."""
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    moving = clshade.Motion(velocity=(3.0, 0.0, 0.0))
    s = dataclasses.replace(s, objects=[dataclasses.replace(o, motion=moving)
                                        if o.name == "sphere" else o for o in s.objects])
    kw = dict(width=200, height=120, supersample=1, shadow_filter="pcf:2", motion_blur=8)
    cpu = r.render_frame(s, want_gbuffer=True, **kw)
    g = clshade.Renderer()
    g.profile = dataclasses.replace(g.profile, device_scan=True, bin_split=256, raster_split=8,
                                    bin_direct_tiles=direct, bin_huge_tiles=huge,
                                    item_group=64, scan_group=1024 if huge == 1024 else 256,
                                    scan_lookback=huge == 1024)
    gpu = g.render_frame(s, want_gbuffer=True, **kw)
    assert np.array_equal(cpu.image, gpu.image)
    assert np.array_equal(cpu.gbuffer.triangle, gpu.gbuffer.triangle)
    assert np.array_equal(cpu.gbuffer.depth, gpu.gbuffer.depth)
    assert cpu.image.std() > 10  # something was drawn


@pytest.mark.parametrize("tile", [4, 8, 16])
def test_raster_tile_sizes_render_the_same_bytes(r, tile):
    """The rasteriser's 4x4, 8x8 and 16x16 tiles (TILE_SIZE) give the defaults' image and
    shadow maps (tile_size 8 for the view, shadow_tile_size 16 on a CPU), on the CPU's paths
    and the GPU's (device scan, binning split, a work-item per tile row; at 16 one per tile:
    PoCL crashes on 16 rows of 16-lane vectors split over work-items)."""
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    kw = dict(width=203, height=117, supersample=1, shadow_filter="pcf:2")
    assert r.tile_size == 8 and r.shadow_tile_size == (16 if r.device.type & 2 else 8)
    want = r.render_frame(s, want_shadow_maps=True, want_linear=False, **kw)
    for gpu in (False, True):
        g = clshade.Renderer()
        g.tile_size = g.shadow_tile_size = tile
        if gpu:
            g.profile = dataclasses.replace(g.profile, device_scan=True, bin_split=256,
                                            raster_split=16 if tile < 16 else 1)
        got = g.render_frame(s, want_shadow_maps=True, want_linear=False, **kw)
        assert np.array_equal(got.image, want.image), (tile, gpu)
        for a, b in zip(got.shadow_maps, want.shadow_maps, strict=True):
            assert np.array_equal(a.depth, b.depth), (tile, gpu)
    for name in ("tile_size", "shadow_tile_size"):
        with pytest.raises(ValueError, match=f"{name} must be 4, 8 or 16"):
            setattr(g, name, 12)


@pytest.mark.parametrize("path", ["device's", "small"])
def test_shadow_maps_without_triangle_ids_are_the_same_depths(path):
    """Shadow maps are rasterised keeping the depth alone (DEPTH_ONLY): the maps, and so the
    image, are the bytes of the full depth test with its triangle-id tie-break, on the
    device's paths and with every small triangle on the small path (its keys merged into
    each map's place in the atlas)."""
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    kw = dict(width=200, height=120, supersample=1, shadow_filter="pcf:2", shadow_map_size=300)
    fast, full = clshade.Renderer(), clshade.Renderer()
    small = dict(small_min_density=0.0) if path == "small" else {}
    fast.profile = dataclasses.replace(fast.profile, **small)
    full.profile = dataclasses.replace(full.profile, depth_only_shadows=False, **small)
    slow = full.render_frame(s, want_shadow_maps=True, **kw)
    fast = fast.render_frame(s, want_shadow_maps=True, **kw)
    if path == "small":
        assert "by atomics" in next(p for p in slow.stages if p.name == "shadow[1]").detail
    assert len(fast.shadow_maps) == len(slow.shadow_maps) == 2
    for a, b in zip(fast.shadow_maps, slow.shadow_maps, strict=True):
        assert np.array_equal(a.depth, b.depth) and (a.depth >= 0).mean() > 0.2
    assert np.array_equal(fast.image, slow.image)


def test_shadow_maps_render_in_place_in_the_atlas(r):
    """Shadow maps are rasterised straight into their places in the atlas (from each map's
    first texel, DeviceProfile.atlas_views), or with the knob off rendered into a buffer of
    their own and copied by place_map: the same maps and image, for maps whose places are
    aligned and not (the second 300x300 map starts 360000 bytes in), also while the atlas
    grows and shrinks between frames."""
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    inplace, copy = clshade.Renderer(), clshade.Renderer()
    inplace.profile = dataclasses.replace(inplace.profile, atlas_views=True)
    copy.profile = dataclasses.replace(copy.profile, atlas_views=False)
    for size in (256, 300, 1024, 256):
        kw = dict(width=160, height=90, supersample=1, shadow_filter="pcf:2",
                  shadow_map_size=size)
        a = inplace.render_frame(s, want_shadow_maps=True, **kw)
        b = copy.render_frame(s, want_shadow_maps=True, **kw)
        assert len(a.shadow_maps) == 2
        assert not any(e == "place_map" for _, _, e, _ in a.launches)
        assert sum(e == "place_map" for _, _, e, _ in b.launches) == len(b.shadow_maps)
        for ma, mb in zip(a.shadow_maps, b.shadow_maps, strict=True):
            assert np.array_equal(ma.depth, mb.depth) and (ma.depth >= 0).mean() > 0.2
        assert np.array_equal(a.image, b.image)


def test_work_groups_over_what_a_kernel_takes_are_capped(r):
    """DeviceProfile.item_group larger than a kernel's CL_KERNEL_WORK_GROUP_SIZE (or the
    device's) launches in the largest group the kernel takes: the same image."""
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    kw = dict(width=96, height=54, supersample=1, shadow_filter="pcf:2")
    want = r.render(s, **kw)
    g = clshade.Renderer()
    g.profile = dataclasses.replace(g.profile, item_group=1 << 20)
    assert np.array_equal(g.render(s, **kw), want)
    assert 1 <= g.gpu.group_limit("setup.cl", "count_triangles") <= g.gpu.max_work_group_size


@pytest.mark.parametrize("case", ["velocity", "velocity-ss2", "direct", "camera"])
def test_image_read_in_bands_is_the_same_bytes(r, case):
    """A GPU's frames end in bands of rows (read_bands), each band's read queued on the read
    queue once its last kernel is done: the blur's reconstruction and the resolve, the
    camera blur, or direct shading, per band (the packing once), give the one-band image,
    waited for or queued ahead three at a time into page-locked arrays; into ordinary
    memory the image is one band, one read."""
    demo = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    scene, kw = {
        "velocity": (clshade.load_scene(ROOT / "scenes" / "motion.toml"), dict(motion_blur=8)),
        "velocity-ss2": (clshade.load_scene(ROOT / "scenes" / "motion.toml"),
                         dict(motion_blur=8, supersample=2)),
        "direct": (demo, dict(supersample=1)),
        "camera": (dataclasses.replace(demo, camera=dataclasses.replace(
            demo.camera, motion=clshade.Motion(velocity=(1.0, 0.0, 0.0)))),
            dict(motion_blur=8, motion_blur_method="camera")),
    }[case]
    kw.update(width=203, height=117)
    want = r.render(scene, **kw)
    # (and the same bytes as a frame that reads its float image too: the velocity blur with
    # the resolve fused in, at one sample a pixel, against the two kernels)
    assert np.array_equal(r.render_frame(scene, **kw).image, want)
    g = clshade.Renderer()
    g.profile = dataclasses.replace(g.profile, read_bands=3, read_band_pixels=5000,
                                    async_readback=True)
    banded = {"velocity": "reconstruct", "velocity-ss2": "reconstruct",
              "direct": "shade_visible", "camera": "camera_blur"}[case]
    f = g.render_frame(scene, want_linear=False, out=g.host_array(want.shape), **kw)
    entries = [e for _, _, e, _ in f.launches]
    assert entries.count(banded) == 3 and entries.count("pack_samples") <= 1
    assert np.array_equal(f.image, want) and want.std() > 5
    # into ordinary memory (a new array, or one of the caller's): one band, one read
    for out in (None, np.empty_like(want)):
        f = g.render_frame(scene, want_linear=False, out=out, **kw)
        assert [e for _, _, e, _ in f.launches].count(banded) == 1
        assert np.array_equal(f.image, want)
    pending = [g.render_async(scene, out=g.host_array(want.shape), **kw) for _ in range(3)]
    for p in pending:
        assert np.array_equal(p.result(), want)


def test_early_head_and_untimed_queues_render_the_same_bytes(r):
    """The passes queued in early_head's groups, each with its own upload (the view's
    rasteriser; the G-buffer; the shadow maps and the shading; then the velocities, their
    tiles and the blur), and queues without profiling (Renderer.pass_times off: each pass's
    ms its host time alone), give the same image; timing comes back when switched on
    again."""
    from clshade.frame.graph import head_groups

    s = clshade.load_scene(ROOT / "scenes" / "motion.toml")
    s = dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=True) for lt in s.lights])
    kw = dict(width=160, height=90, shadow_filter="pcf:2", motion_blur=8)
    want = r.render(s, **kw)
    groups = [[p.name for p in grp] for grp in head_groups(r.plan(s, **kw))]
    assert groups == [["vertex", "setup", "bin", "raster"], ["gbuffer"],
                      ["shadow[0]", "shadow[1]", "shade"], ["velocity", "tiles", "blur"]]
    g = clshade.Renderer()
    g.profile = dataclasses.replace(g.profile, early_head=True, read_bands=2,
                                    read_band_pixels=5000, async_readback=True)
    f = g.render_frame(s, want_linear=False, **kw)
    plan = g.plan(s, **kw)
    assert [p.name for p in plan] == sum(groups, [])  # as queued
    assert [[p.name for p in grp] for grp in head_groups(plan)] == groups  # the same again
    entries = [e for _, _, e, _ in f.launches]
    shadows = [i for i, e in enumerate(entries) if e == "transform_vertices" and i > 0]
    assert entries.index("build_gbuffer") < min(shadows)
    assert max(shadows) < entries.index("shade_pixels") < entries.index("build_velocity")
    assert np.array_equal(f.image, want)
    g.pass_times = False
    assert np.array_equal(g.render(s, **kw), want)
    assert all(p.ms < 5.0 for p in g.stages)  # (host time: the CPU's kernels take longer)
    g.pass_times = True
    assert np.array_equal(g.render(s, **kw), want)
    assert sum(p.ms for p in g.stages) > 0


@pytest.mark.parametrize("name", ["demo", "shadows", "motion", "wave", "toon"])
def test_a_gpus_whole_profile_renders_every_bundled_scene_the_same(r, name):
    """Every bundled scene with all of a GPU's paths at once (prefix sums on the device in
    one launch each, frames sized from the frame before, binning split and by box size, the
    small-triangle class with shadow maps from their sources, written in place in the
    atlas, the shadow-free passes queued first, the image read in bands into a page-locked
    array, the second read queue, queues without profiling) gives the CPU's bytes, frame
    after frame."""
    from clshade.paths import scene_dir

    s = clshade.load_scene(scene_dir() / f"{name}.toml")
    kw = dict(width=160, height=96)
    want = r.render(s, **kw)
    g = clshade.Renderer()
    g.profile = dataclasses.replace(
        g.profile, device_scan=True, scan_lookback=True, device_counts=True, bin_split=256,
        raster_split=8, item_group=64, scan_group=256, small_triangles=16,
        small_min_density=0.0, small_from_source=True, early_head=True,
        read_bands=4, read_band_pixels=2000, async_readback=True, setup_slots=0)
    g.pass_times = False
    out = g.host_array(want.shape)
    for _ in range(3):  # (the first frame sizes its passes by reading back, the rest not)
        assert np.array_equal(g.render(s, out=out, **kw), want)
    assert want.std() > 5
