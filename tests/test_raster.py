"""Coverage: the rasteriser against a numpy reference of the same fixed-point rules."""

import dataclasses

import numpy as np
import pytest
import reference as ref

import clshade

W, H = 64, 32  # W*256 and H*256 are powers of two: dyadic vertices snap exactly


def clip_from_subpixel(sx, sy, z, width=W, height=H):
    """Clip positions (w = 1) whose snapped screen positions are exactly (sx, sy)."""
    x = 2.0 * np.asarray(sx, float) / (width * 256) - 1.0
    y = 1.0 - 2.0 * np.asarray(sy, float) / (height * 256)
    z = np.broadcast_to(z, x.shape)
    return np.stack([x, y, z, np.ones_like(x)], 1).astype(np.float32)


def random_triangles(rng, n):
    kinds = rng.integers(0, 3, n)
    sx = rng.integers(-2048, W * 256 + 2048, (n, 3))
    sy = rng.integers(-2048, H * 256 + 2048, (n, 3))
    # a third of them with vertices exactly on pixel centres
    centre = kinds == 1
    sx[centre] = sx[centre] // 256 * 256 + 128
    sy[centre] = sy[centre] // 256 * 256 + 128
    # a third slivers: the third vertex close to the line through the first two
    sl = np.nonzero(kinds == 2)[0]
    t = rng.random(len(sl))
    sx[sl, 2] = (sx[sl, 0] + t * (sx[sl, 1] - sx[sl, 0])).astype(int) + rng.integers(-3, 4, len(sl))
    sy[sl, 2] = (sy[sl, 0] + t * (sy[sl, 1] - sy[sl, 0])).astype(int) + rng.integers(-3, 4, len(sl))
    return sx, sy


def test_snap_reference_agrees_for_dyadic_vertices():
    sx, sy = np.array([0, 128, 16384, -300]), np.array([0, 8192, 77, 9000])
    s = ref.snap(clip_from_subpixel(sx, sy, 0.5), W, H)
    assert (s[:, 0] == sx).all() and (s[:, 1] == sy).all()


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_triangles_match_reference_pixel_for_pixel(renderer, seed):
    rng = np.random.default_rng(seed)
    n = 120
    sx, sy = random_triangles(rng, n)
    depth = rng.permutation(n) / n * 0.9 + 0.05  # distinct depths, no ties
    clip = np.concatenate([clip_from_subpixel(sx[i], sy[i], depth[i]) for i in range(n)])
    tris = np.arange(3 * n).reshape(n, 3)
    # reversed-Z: the largest depth is nearest; the reference keeps that triangle
    s = ref.snap(clip, W, H)
    best = np.full((H, W), -1.0)
    owner = np.full((H, W), -1)
    covered_any = 0
    for i in range(n):
        c = ref.coverage(s[tris[i]], W, H)
        covered_any += c.sum()
        take = c & (depth[i] > best)
        best[take], owner[take] = depth[i], i
    assert covered_any > 500  # the test draws something
    ids, d = renderer.rasterize(clip, tris, W, H)
    assert np.array_equal(ids, owner), f"{(ids != owner).sum()} pixels differ"
    np.testing.assert_allclose(d[owner >= 0], best[owner >= 0], rtol=1e-6)


def test_each_random_triangle_alone(renderer):
    """One triangle at a time: coverage is exactly the reference's, slivers included."""
    rng = np.random.default_rng(7)
    sx, sy = random_triangles(rng, 60)
    for i in range(60):
        clip = clip_from_subpixel(sx[i], sy[i], 0.5)
        ids, _ = renderer.rasterize(clip, [[0, 1, 2]], W, H)
        want = ref.coverage(ref.snap(clip, W, H), W, H)
        assert np.array_equal(ids == 0, want), f"triangle {i}: {sx[i]}, {sy[i]}"


EVERY_SIZE = (2048, 1024)  # w*256 and h*256 powers of two, as W and H


def every_size_triangles(n=24, seed=5):
    """n triangles from about 4 pixels to 3 screens across at EVERY_SIZE, at distinct depths:
    (clip positions, triangles, depths)."""
    w, h = EVERY_SIZE
    rng = np.random.default_rng(seed)
    size = np.exp(rng.uniform(np.log(4 * 256), np.log(3 * w * 256), n))
    centre = rng.uniform(0, (w * 256, h * 256), (n, 2))
    turn = rng.uniform(0, 2 * np.pi, (n, 3))
    sx = (centre[:, :1] + size[:, None] * np.cos(turn)).astype(int)
    sy = (centre[:, 1:] + size[:, None] * np.sin(turn)).astype(int)
    depth = rng.permutation(n) / n * 0.9 + 0.05
    clip = np.concatenate([clip_from_subpixel(sx[i], sy[i], depth[i], w, h) for i in range(n)])
    return clip, np.arange(3 * n).reshape(n, 3), depth


def test_triangles_of_every_size_match_reference_at_2048x1024(renderer):
    """Triangles from a few pixels to wider than the screen: tiles whose edge functions fit
    in 32 bits, evaluated so (raster.cl's edges_fit_int), beside tiles that need 64, each
    pixel the reference's and each depth the triangle's."""
    (w, h), n = EVERY_SIZE, 24
    clip, tris, depth = every_size_triangles(n)
    s = ref.snap(clip, w, h)
    best, owner = np.full((h, w), -1.0), np.full((h, w), -1)
    for i in range(n):
        take = ref.coverage(s[tris[i]], w, h) & (depth[i] > best)
        best[take], owner[take] = depth[i], i
    assert len(np.unique(owner)) > n // 2  # most triangles show
    ids, d = renderer.rasterize(clip, tris, w, h)
    assert np.array_equal(ids, owner), f"{(ids != owner).sum()} pixels differ"
    np.testing.assert_allclose(d[owner >= 0], best[owner >= 0], rtol=1e-6)


def test_jittered_grid_covers_every_pixel_exactly_once(renderer):
    rng = np.random.default_rng(11)
    nx, ny = 9, 6
    gx = np.linspace(-512, W * 256 + 512, nx + 1)
    gy = np.linspace(-512, H * 256 + 512, ny + 1)
    X, Y = np.meshgrid(gx, gy)
    X[1:-1, 1:-1] += rng.integers(-400, 400, X[1:-1, 1:-1].shape)
    Y[1:-1, 1:-1] += rng.integers(-400, 400, Y[1:-1, 1:-1].shape)
    # vertices on pixel centres and tile borders too
    X[2, 2], Y[2, 2] = 8 * 256, 8 * 256
    X[3, 4], Y[3, 4] = 24 * 256 + 128, 16 * 256 + 128
    clip = clip_from_subpixel(X.ravel().astype(int), Y.ravel().astype(int), 0.5)
    tris = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 1, a + nx + 2
            tris += [[a, c, b], [b, c, d]] if (i + j) % 2 else [[a, c, d], [a, d, b]]
    count, owner = ref.coverage_counts(clip, tris, W, H)
    assert (count == 1).all(), "the reference itself leaves holes or overlaps"
    ids, _ = renderer.rasterize(clip, tris, W, H)
    assert np.array_equal(ids, owner)


def test_fan_of_thin_triangles_has_no_hole_or_overlap(renderer):
    n = 400
    cx, cy = 31 * 256 + 128, 15 * 256 + 128  # the shared vertex on a pixel centre
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rx = np.rint(cx + 60 * 256 * np.cos(a)).astype(int)
    ry = np.rint(cy + 60 * 256 * np.sin(a)).astype(int)
    sx, sy = np.concatenate([[cx], rx]), np.concatenate([[cy], ry])
    clip = clip_from_subpixel(sx, sy, 0.5)
    tris = [[0, 1 + i, 1 + (i + 1) % n] for i in range(n)]
    count, owner = ref.coverage_counts(clip, tris, W, H)
    assert count.max() == 1 and (count == 1).all()  # the fan covers the whole 64x32 screen
    ids, _ = renderer.rasterize(clip, tris, W, H)
    assert np.array_equal(ids, owner)


def _closed_scene(mesh, rotate, size):
    return clshade.Scene(
        render=clshade.RenderSettings(width=size[0], height=size[1]),
        camera=clshade.Camera(position=(0.3, 0.7, 3.2), target=(0, 0, 0), fov=50),
        lights=[clshade.Light(type="directional", direction=(0, -1, -1))],
        objects=[clshade.Object(mesh=mesh, rotate=rotate)])


@pytest.mark.parametrize("mesh,rotate,size", [
    (clshade.sphere(1.0, 37, 19), (13, 27, 5), (97, 61)),
    (clshade.torus(0.8, 0.35, 41, 23), (61, 17, 0), (160, 90)),
    (clshade.cube(1.3), (35, 45, 10), (83, 83)),
])
def test_closed_mesh_front_and_back_cover_the_same_pixels(renderer, mesh, rotate, size):
    """A closed mesh: every pixel a back face covers, a front face covers too (no cracks)."""
    scene = _closed_scene(mesh, rotate, size)
    front = renderer.gbuffer(scene, cull="back").object >= 0
    back = renderer.gbuffer(scene, cull="front").object >= 0
    assert front.sum() > 0.05 * front.size
    assert np.array_equal(front, back), f"{(front != back).sum()} pixels crack"


def test_stage_list_names_what_ran(renderer):
    scene = _closed_scene(clshade.cube(), (0, 0, 0), (32, 32))
    renderer.render(scene)  # lit straight from the visibility buffer
    assert [s.name for s in renderer.stages] == ["vertex", "setup", "bin", "raster", "shade"]
    assert all(s.ms >= 0 for s in renderer.stages)
    renderer.render_float(scene)  # the float image: through the G-buffer and the resolve
    names = [s.name for s in renderer.stages]
    assert names == ["vertex", "setup", "bin", "raster", "gbuffer", "shade", "resolve"]


def test_binning_spread_over_work_items_gives_the_same_pixels(renderer):
    """On a GPU each triangle's tiles are spread over 256 work-items (raster.cl bin_*); the
    lists then come in another order, and the pixels must not change."""
    rng = np.random.default_rng(3)
    n = 80
    sx, sy = random_triangles(rng, n)
    sx[:4] *= 3  # a few huge ones, spanning most tiles
    depth = rng.permutation(n) / n * 0.9 + 0.05
    clip = np.concatenate([clip_from_subpixel(sx[i], sy[i], depth[i]) for i in range(n)])
    tris = np.arange(3 * n).reshape(n, 3)
    one = renderer.rasterize(clip, tris, W, H)
    saved = renderer.profile
    try:
        renderer.profile = dataclasses.replace(saved, bin_split=7)
        spread = renderer.rasterize(clip, tris, W, H)
    finally:
        renderer.profile = saved
    assert np.array_equal(one[0], spread[0]) and np.array_equal(one[1], spread[1])
    assert (one[0] >= 0).mean() > 0.5
