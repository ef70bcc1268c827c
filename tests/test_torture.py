"""The torture suite: scenes built to break a renderer, each with its stated expectation.

(The foundation's hard cases are in test_hard_cases.py, random ones in test_properties.py;
bad input, NaN and infinity included, in test_bad_input.py.)  Every buffer a frame produces
is checked for NaN and infinity here.
"""

import dataclasses

import numpy as np
import pytest
import reference as ref

import clshade

W, H = 96, 64
MAT = clshade.Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.7, 0.7, 0.7),
                       specular=(0.5, 0.5, 0.5), shininess=20.0)


def all_finite(renderer, scene, **kw):
    """Render with every buffer read back; assert none holds NaN or infinity."""
    f = renderer.render_frame(scene, want_gbuffer=True, want_shadow_maps=True, **kw)
    assert np.isfinite(f.linear).all() and f.linear.min() >= 0 and f.linear.max() <= 1
    g = f.gbuffer
    for name in ("depth", "normal", "position"):
        assert np.isfinite(getattr(g, name)).all(), name
    for m in f.shadow_maps:
        assert np.isfinite(m.depth).all()
    return f


def ground_scene(lights, objects=(), **render):
    settings = dict(width=W, height=H)
    settings.update(render)
    return clshade.Scene(
        render=clshade.RenderSettings(**settings),
        camera=clshade.Camera(position=(0.0, 3.0, 5.0), target=(0.0, 0.0, 0.0)),
        ambient=(0.1, 0.1, 0.1), lights=lights,
        objects=[clshade.Object(mesh=clshade.plane(8.0, 8), material=MAT), *objects])


# ------------------------------------------------------------------ lights

def test_light_exactly_at_the_surface(renderer):
    """A point light lying on the ground (and one at a vertex of it): N.L = 0 across the
    plane, so it adds nothing there; at the vertex itself (distance 0) the light counts as
    head-on.  No NaN, nothing from the light beyond the ambient terms away from it."""
    for pos in ((0.3, 0.0, 0.7), (1.0, 0.0, 1.0)):  # (1, 0, 1): a vertex of the 8x8 grid
        light = clshade.Light(type="point", position=pos, ambient=(0, 0, 0),
                              specular=(0, 0, 0), attenuation=(1.0, 0.0, 0.0))
        f = all_finite(renderer, ground_scene([light]))
        unlit = renderer.render_float(ground_scene([]))
        lifted = np.abs(f.linear - unlit).max(-1)[f.gbuffer.object == 0]
        assert (lifted < 1e-5).mean() > 0.99, lifted.max()


def test_quadratic_only_attenuation_with_the_light_on_the_surface(renderer):
    """attenuation [0, 0, 1]: 1/d^2 goes to infinity at the light; the colour saturates
    (clamped to 1), it never becomes NaN."""
    light = clshade.Light(type="point", position=(0.0, 0.0, 0.0), attenuation=(0.0, 0.0, 1.0),
                          ambient=(0.5, 0.5, 0.5))
    f = all_finite(renderer, ground_scene([light]))
    assert f.linear.max() == 1.0


def test_grazing_light_adds_only_ambient(renderer):
    """A directional light parallel to the ground: N.L = 0 exactly on it."""
    light = clshade.Light(type="directional", direction=(1.0, 0.0, 0.0), ambient=(0, 0, 0),
                          shadows=True)
    f = all_finite(renderer, ground_scene([light]))
    base = renderer.render_float(ground_scene([]))
    ground = f.gbuffer.object == 0
    assert np.abs(f.linear - base)[ground].max() < 1e-6


def test_spot_with_inner_equal_to_outer_has_a_hard_edge(renderer):
    spot = dict(type="spot", position=(0.0, 3.0, 0.0), direction=(0.0, -1.0, 0.0),
                inner_cone=25.0, outer_cone=25.0, ambient=(0, 0, 0), specular=(0, 0, 0),
                diffuse=(1.0, 1.0, 1.0))
    scene = ground_scene([clshade.Light(**spot)])
    f = all_finite(renderer, scene)
    lit = renderer.render_float(ground_scene([clshade.Light(**dict(spot, outer_cone=90.0,
                                                                   inner_cone=90.0))]))
    dark = renderer.render_float(ground_scene([]))
    ground = f.gbuffer.object == 0
    # every ground pixel is either fully in the cone or fully out of it
    full = np.abs(f.linear - lit).max(-1) < 1e-5
    none = np.abs(f.linear - dark).max(-1) < 1e-5
    assert (full | none)[ground].all()
    assert full[ground].mean() > 0.05 and none[ground].mean() > 0.05
    # and the edge is where the cone says: the angle from the axis to each ground point
    P = f.gbuffer.position[ground]
    view = scene.camera.view()
    world = (np.c_[P, np.ones(len(P))] @ np.linalg.inv(view).T)[:, :3]
    to = world - spot["position"]
    cos_a = -to[:, 1] / np.linalg.norm(to, axis=1)
    margin = np.abs(np.degrees(np.arccos(np.clip(cos_a, -1, 1))) - 25.0) > 0.2
    assert np.array_equal(full[ground][margin], (cos_a >= np.cos(np.radians(25.0)))[margin])


def test_non_normalised_normals_shade_as_unit_normals(renderer):
    m = clshade.sphere(1.0, 48, 24)

    def scene(k):
        mesh = clshade.Mesh(m.positions, m.normals * k, m.faces)
        return ground_scene([clshade.Light(type="point", position=(1.0, 3.0, 2.0))],
                            [clshade.Object(mesh=mesh, translate=(0, 1, 0), material=MAT)])
    base = renderer.render(scene(1.0)).astype(int)
    for k in (1e-3, 1e3):
        assert np.abs(renderer.render(scene(k)).astype(int) - base).max() <= 1, k


# ------------------------------------------------------------------ geometry and precision

def test_coplanar_surfaces_a_hair_apart_at_a_million_to_one(renderer):
    """Two ground planes 2 mm apart seen from 2 to 50 m, near 0.01 and far 10^4: the upper
    one wins at every pixel (reversed-Z float depth keeps 2 mm at 50 m)."""
    upper = clshade.Object(mesh=clshade.plane(100.0, 4), translate=(0, 0.002, 0), material=MAT)
    lower = clshade.Object(mesh=clshade.plane(100.0, 4), material=MAT)
    for order in ((upper, lower), (lower, upper)):
        scene = clshade.Scene(render=clshade.RenderSettings(width=W, height=H),
                              camera=clshade.Camera(position=(0, 1.5, 0), target=(0, 0, -4),
                                                    near=0.01, far=1e4, fov=60),
                              lights=[clshade.Light(type="directional")], objects=list(order))
        g = all_finite(renderer, scene).gbuffer
        dist = np.linalg.norm(g.position, axis=-1)
        seen = (g.object >= 0) & (dist < 50.0)
        assert seen.mean() > 0.3
        assert (g.object[seen] == order.index(upper)).all()


def test_a_million_kilometres_from_the_origin(renderer):
    """Offsets of 10^6 (float32 spacing there is 0.06): positions are composed relative to
    the camera in float64, so the image is the one at the origin, within one 8-bit step."""
    def scene(o):
        o = np.asarray(o, float)
        return clshade.Scene(
            render=clshade.RenderSettings(width=W, height=H),
            camera=clshade.Camera(position=tuple(o + (0, 2, 4)), target=tuple(o)),
            lights=[clshade.Light(type="point", position=tuple(o + (1, 3, 1)))],
            objects=[clshade.Object(mesh=clshade.sphere(1.0, 32, 16), translate=tuple(o),
                                    material=MAT),
                     clshade.Object(mesh=clshade.plane(6.0), translate=tuple(o - (0, 1, 0)),
                                    material=MAT)])
    a = renderer.render_frame(scene((0, 0, 0)), want_gbuffer=True)
    b = renderer.render_frame(scene((1e6, 1e6, -1e6)), want_gbuffer=True)
    same = a.gbuffer.object == b.gbuffer.object
    assert same.mean() > 0.998
    assert np.abs(a.image.astype(int) - b.image)[same].max() <= 1


def test_a_million_triangles_in_one_tile(renderer):
    """10^6 triangles all inside the first 8x8 tile, each at its own depth: the fine raster
    walks one list of a million; each pixel shows the nearest triangle over its centre, as
    numpy computes it."""
    rng = np.random.default_rng(5)
    n = 1_000_000
    w, h = 32, 16
    s = rng.integers(0, 8 * 256, (n, 3, 2))  # 1/256 px, inside pixels 0..7
    depth = (rng.permutation(n) + 0.5) / n * 0.9 + 0.05
    x = 2.0 * s[..., 0] / (w * 256) - 1.0
    y = 1.0 - 2.0 * s[..., 1] / (h * 256)
    clip = np.stack([x, y, np.broadcast_to(depth[:, None], x.shape), np.ones_like(x)], -1)
    clip = clip.reshape(-1, 4).astype(np.float32)
    ids, d = renderer.rasterize(clip, np.arange(3 * n).reshape(n, 3), w, h)
    assert np.isfinite(d).all()
    assert (ids[:, 8:] == -1).all() and (ids[8:] == -1).all()  # nothing outside the tile

    # the reference: the fill rule's edge functions for all triangles at the 64 centres
    snapped = ref.snap(clip, w, h).reshape(n, 3, 2)
    px, py = np.meshgrid(np.arange(8) * 256 + 128, np.arange(8) * 256 + 128)
    px, py = px.ravel(), py.ravel()
    best = np.full(64, -1.0)
    owner = np.full(64, -1)
    for c0 in range(0, n, 100_000):
        t = snapped[c0:c0 + 100_000].copy()
        area = ((t[:, 1, 0] - t[:, 0, 0]) * (t[:, 2, 1] - t[:, 0, 1])
                - (t[:, 1, 1] - t[:, 0, 1]) * (t[:, 2, 0] - t[:, 0, 0]))
        flip = area < 0
        t[flip] = t[flip][:, [0, 2, 1]]
        inside = (area != 0)[:, None] & np.ones((1, 64), bool)
        for k in range(3):
            a, b = t[:, k], t[:, (k + 1) % 3]
            dx, dy = (b[:, 0] - a[:, 0])[:, None], (b[:, 1] - a[:, 1])[:, None]
            e = dx * (py[None] - a[:, 1:2]) - dy * (px[None] - a[:, 0:1])
            top_left = (dy < 0) | ((dy == 0) & (dx > 0))
            inside &= np.where(top_left, e >= 0, e > 0)
        z = np.where(inside, depth[c0:c0 + 100_000, None], -1.0)
        i = z.argmax(0)
        better = z[i, np.arange(64)] > best
        best[better] = z[i, np.arange(64)][better]
        owner[better] = c0 + i[better]
    assert (owner >= 0).all()
    assert np.array_equal(ids[:8, :8].ravel(), owner)


# ------------------------------------------------------------------ every buffer finite

@pytest.mark.parametrize("method", ["velocity", "camera"])
def test_a_torture_scene_leaves_no_nan_in_any_buffer(renderer, method):
    """Lights at surfaces and grazing, a camera inside the far plane's reach, an object
    crossing the near plane and moving fast, every shadow type: all buffers finite."""
    lights = [clshade.Light(type="point", position=(0.0, 0.0, 0.0), shadows=True,
                            attenuation=(0.0, 0.0, 1.0)),
              clshade.Light(type="directional", direction=(1.0, 0.0, 0.0), shadows=True),
              clshade.Light(type="spot", position=(0, 2.0, 0.0), direction=(0, -1, 0),
                            inner_cone=30.0, outer_cone=30.0, shadows=True)]
    box = clshade.Object(mesh=clshade.cube(2.0), translate=(0.0, 2.8, 4.6), material=MAT,
                         motion=clshade.Motion(velocity=(400.0, 0.0, 0.0)))
    scene = dataclasses.replace(ground_scene(lights, [box], motion_blur=8,
                                             shadow_filter="pcss:16"),
                                camera=clshade.Camera(position=(0.0, 3.0, 5.0),
                                                      target=(0.0, 0.0, 0.0), near=0.3))
    all_finite(renderer, scene, motion_blur_method=method)
    v = renderer.velocity(scene)
    assert np.isfinite(v).all()
