"""Shadow mapping against analytic shadows, CPU ray casting, and exact PCF fractions."""

import dataclasses

import numpy as np
import pytest
import reference as ref

import clshade

W, H = 160, 120
GREY = clshade.Material(ambient=(0, 0, 0), diffuse=(0.8, 0.8, 0.8), specular=(0, 0, 0))


def shadow_scene(objects, light, camera, *, filt="pcf16", size=1024, **render):
    return clshade.Scene(
        render=clshade.RenderSettings(width=W, height=H, shading="shadow", shadow_filter=filt,
                                      shadow_map_size=size, **render),
        camera=camera, lights=[light], objects=objects)


def world_to_pixel(scene, points):
    cam = scene.camera
    m = cam.projection(scene.render.width / scene.render.height) @ cam.view()
    p = np.c_[np.asarray(points, float), np.ones(len(points))] @ m.T
    ndc = p[:, :2] / p[:, 3:]
    x = ((ndc[:, 0] + 1) / 2 * scene.render.width).astype(int)
    y = ((1 - ndc[:, 1]) / 2 * scene.render.height).astype(int)
    return y, x


# ------------------------------------------------------------------ sphere over a plane

SUN = np.array([0.5, -1.0, 0.3]) / np.linalg.norm([0.5, -1.0, 0.3])
CENTRE, RADIUS = np.array([0.0, 1.5, 0.0]), 1.0
EYE, TARGET = (0.5, 9.0, 3.0), (0.8, 0.0, 0.3)


def sphere_over_plane(filt, cast=True):
    return shadow_scene(
        [clshade.Object(mesh=clshade.plane(12.0), material=GREY),
         clshade.Object(mesh=clshade.sphere(RADIUS, 96, 48), translate=tuple(CENTRE),
                        material=GREY, cast_shadows=cast)],
        clshade.Light(type="directional", direction=tuple(SUN), shadows=True),
        clshade.Camera(position=EYE, target=TARGET, fov=40), filt=filt)


def ellipse_reference():
    """Per pixel: does the camera ray hit the plane (not the sphere), and the signed distance
    (perpendicular to the light) of the plane point's light ray from the sphere's outline."""
    dirs = ref.camera_rays(EYE, TARGET, (0, 1, 0), 40, W, H)
    t_sphere, _ = ref.hit_sphere(EYE, dirs, CENTRE, RADIUS * 1.02)
    t = ref.hit_plane_y(np.asarray(EYE), dirs, 0.0)
    X = np.asarray(EYE) + dirs * np.where(np.isfinite(t), t, 0)[..., None]
    on_plane = np.isfinite(t) & ~np.isfinite(t_sphere) & (np.abs(X[..., [0, 2]]) < 5.9).all(-1)
    u = -SUN
    cx = CENTRE - X
    along = (cx * u).sum(-1)
    dist = np.linalg.norm(cx - along[..., None] * u, axis=-1)
    return on_plane, dist - RADIUS  # negative: inside the shadow


@pytest.mark.parametrize("filt", ["hard", "pcf16", "disk:16"])
def test_sphere_shadow_on_a_plane_is_the_analytic_ellipse(renderer, filt):
    scene = sphere_over_plane(filt)
    vis = renderer.render_float(scene)[..., 0]
    texel = renderer.shadow_maps(scene)[0].faces[0].texel_scale()
    on_plane, delta = ellipse_reference()
    reach = clshade.shadows.filters.filter_of(clshade.shadows.filters.parse_filter(filt)).reach(2.0)
    band = (reach + 2.0) * texel
    inside = on_plane & (delta < -band)
    outside = on_plane & (delta > band)
    assert inside.sum() > 300 and outside.sum() > 3000
    assert (vis[inside] == 0.0).all(), f"{(vis[inside] != 0).sum()} lit pixels in the umbra"
    assert (vis[outside] == 1.0).all(), f"{(vis[outside] != 1).sum()} shadowed outside"


def test_an_object_that_casts_no_shadow_leaves_the_plane_lit(renderer):
    vis = renderer.render_float(sphere_over_plane("pcf16", cast=False))[..., 0]
    on_plane, _ = ellipse_reference()
    assert (vis[on_plane] == 1.0).all()


# ------------------------------------------------------------------ torus self-shadowing

def torus_sdf(p, major, minor):
    q = np.stack([np.linalg.norm(p[..., [0, 2]], axis=-1) - major, p[..., 1]], -1)
    return np.linalg.norm(q, axis=-1) - minor


def test_torus_self_shadowing_matches_rays_cast_on_the_cpu(renderer):
    major, minor = 1.0, 0.45
    light_dir = np.array([1.0, -0.3, 0.1]) / np.linalg.norm([1.0, -0.3, 0.1])
    torus = clshade.Object(mesh=clshade.torus(major, minor, 192, 96), rotate=(60, 0, 10),
                           material=GREY)
    scene = shadow_scene([torus], clshade.Light(type="directional", direction=tuple(light_dir),
                                                shadows=True),
                         clshade.Camera(position=(-3.0, 2.2, 1.0), target=(0, 0, 0), fov=45),
                         filt="hard", size=2048)
    vis = renderer.render_float(scene)[..., 0]
    g = renderer.gbuffer(scene)
    hit = g.object == 0
    inv_view = np.linalg.inv(scene.camera.view())
    P = g.position[hit] @ inv_view[:3, :3].T + inv_view[:3, 3]
    N = g.normal[hit] @ inv_view[:3, :3].T
    facing = (N @ -light_dir) > 0.1  # N.L: the shadow test matters only where light arrives
    inv_model = np.linalg.inv(torus.model_matrix())
    to_local = lambda x: x @ inv_model[:3, :3].T + inv_model[:3, 3]  # noqa: E731
    # sphere-trace from each point towards the light against the analytic torus
    o = P + N * 2e-3
    t = np.full(len(P), 2e-3)
    occluded = np.zeros(len(P), bool)
    for _ in range(300):
        d = torus_sdf(to_local(o + t[:, None] * -light_dir), major, minor)
        occluded |= d < 1e-4
        t = np.where(occluded, t, t + np.maximum(d, 1e-4))
    ray_lit = ~occluded
    got_lit = vis[hit] > 0.5
    mismatch = (ray_lit != got_lit)[facing].mean()
    shadowed = (~ray_lit[facing]).mean()
    print(f"torus: {facing.sum()} lit-side pixels, {shadowed:.1%} in self-shadow, "
          f"mismatch {mismatch:.2%}")
    assert shadowed > 0.1  # the torus really shadows itself
    assert mismatch < 0.01


# ------------------------------------------------------------------ exact PCF fractions

@pytest.mark.parametrize("k", [2, 4, 8])
def test_pcf_fractions_at_a_straight_edge_are_exactly_the_grid_counts(renderer, k):
    """Light straight down, an occluder half-plane x < 0 above the ground: with nearest
    comparisons each pixel's visibility is the number of its K x K grid texels (looked up in
    the map numpy reads back) that hold ground rather than occluder, divided by K * K; a
    straight edge makes those exactly the fractions j / K."""
    occluder = clshade.Object(mesh=clshade.plane((10.0, 10.0)), translate=(-5.0, 1.0, 0.0),
                              material=GREY)
    ground = clshade.Object(mesh=clshade.plane(10.0), material=GREY)
    scene = shadow_scene([ground, occluder],
                         clshade.Light(type="directional", direction=(0, -1, 0), shadows=True),
                         clshade.Camera(position=(0.0, 0.9, 0.0), target=(0, 0, 0),
                                        up=(0, 0, -1), fov=60, near=0.01),
                         filt=f"pcf:{k}", size=512)
    vis = renderer.render_float(scene)[..., 0]
    sm = renderer.shadow_maps(scene)[0]
    face = sm.faces[0]
    g = renderer.gbuffer(scene)
    assert (g.object == 0).all()  # the camera sits under the occluder and sees ground only
    inv_view = np.linalg.inv(scene.camera.view())
    P = g.position.reshape(-1, 3) @ inv_view[:3, :3].T + inv_view[:3, 3]
    clip = np.c_[P, np.ones(len(P))] @ (face.proj @ face.view).T
    tx = (clip[:, 0] / clip[:, 3] * 0.5 + 0.5) * face.width
    ty = (0.5 - clip[:, 1] / clip[:, 3] * 0.5) * face.height
    offsets = np.arange(k) - (k - 1) / 2
    gx = tx[:, None, None] + offsets[None, None, :]
    gy = ty[:, None, None] + offsets[None, :, None]
    ix, iy = np.floor(gx).astype(int), np.floor(gy).astype(int)
    inside = (ix >= 0) & (iy >= 0) & (ix < face.width) & (iy < face.height)
    texels = np.where(inside, sm.depth[0][iy.clip(0, face.height - 1),
                                         ix.clip(0, face.width - 1)], -1.0)
    occluder_z = sm.depth[0].max()  # reversed z: the occluder is the nearest surface
    want = (texels < 0.5 * occluder_z).mean((1, 2)).reshape(H, W)
    # float32 on the device, float64 here: skip taps within 1e-3 texel of a texel boundary
    frac = lambda t: np.abs(t - np.round(t))  # noqa: E731
    clear = ((frac(gx) > 1e-3) & (frac(gy) > 1e-3)).all((1, 2)).reshape(H, W)
    assert clear.mean() > 0.99
    assert set(np.unique(want)) == {j / k for j in range(k + 1)}
    np.testing.assert_allclose(vis[clear], want[clear], atol=1e-6)


# ------------------------------------------------------------------ acne, contact, cube maps

@pytest.mark.parametrize("angle", [0.0, 45.0, 70.0, 80.0, 85.0, 88.0])
def test_no_acne_on_a_lit_plane_up_to_grazing_light(renderer, angle):
    a = np.radians(angle)
    light = clshade.Light(type="directional", direction=(np.sin(a), -np.cos(a), 0.2 * np.sin(a)),
                          shadows=True)
    scene = shadow_scene([clshade.Object(mesh=clshade.plane(8.0, 4), rotate=(10, 20, 5),
                                         material=GREY)],
                         light, clshade.Camera(position=(1.0, 5.0, 6.0), target=(0, 0, 0)))
    vis = renderer.render_float(scene)[..., 0]
    plane = renderer.gbuffer(scene).object == 0
    assert plane.sum() > 3000
    assert (vis[plane] == 1.0).all(), f"{(vis[plane] < 1).sum()} pixels of acne at {angle} deg"


@pytest.mark.parametrize("filt", ["hard", "bilinear", "pcss"])
def test_no_acne_at_grazing_with_other_filters(renderer, filt):
    a = np.radians(84.0)
    light = clshade.Light(type="directional", direction=(np.sin(a), -np.cos(a), 0.0),
                          shadows=True)
    scene = shadow_scene([clshade.Object(mesh=clshade.plane(8.0), material=GREY)], light,
                         clshade.Camera(position=(1.0, 5.0, 6.0), target=(0, 0, 0)), filt=filt)
    vis = renderer.render_float(scene)[..., 0]
    plane = renderer.gbuffer(scene).object == 0
    assert (vis[plane] == 1.0).all()


def test_shadow_of_a_cube_starts_at_the_contact_line(renderer):
    light = clshade.Light(type="directional", direction=(1.0, -1.0, 0.0), shadows=True)
    scene = shadow_scene([clshade.Object(mesh=clshade.plane(6.0), material=GREY),
                          clshade.Object(mesh=clshade.cube(1.0), translate=(0, 0.5, 0),
                                         material=GREY)],
                         light, clshade.Camera(position=(1.5, 4.0, 3.0), target=(0.8, 0, 0)),
                         size=2048)
    vis = renderer.render_float(scene)[..., 0]
    texel = renderer.shadow_maps(scene)[0].faces[0].texel_scale()
    g = renderer.gbuffer(scene)
    inv_view = np.linalg.inv(scene.camera.view())
    ground = g.object == 0
    P = g.position[ground] @ inv_view[:3, :3].T + inv_view[:3, 3]
    v = vis[ground]
    x, z = P[:, 0], np.abs(P[:, 2])
    # the analytic shadow on the ground is 0.5 < x < 1.5, |z| < 0.5; the cube stands on
    # -0.5 < x < 0.5.  Outside the filter's band around the outline the answer is exact.
    band = (clshade.shadows.filters.filter_of(clshade.shadows.filters.parse_filter("pcf16")).reach(2.0)
            + 2.0) * texel
    umbra = (x > 0.5) & (x < 1.5 - band) & (z < 0.5 - band)
    lit = (x > 0.5) & ((x > 1.5 + band) | (z > 0.5 + band))
    assert umbra.sum() > 200 and lit.sum() > 1000
    assert (v[umbra] == 0.0).all(), f"{(v[umbra] > 0).sum()} lit pixels in the cube's shadow"
    assert (v[lit] == 1.0).all()
    contact = umbra & (x < 0.5 + 0.04)  # the first ground pixels beside the cube's face
    assert contact.sum() >= 10, "no ground pixels seen at the contact line"


def test_point_light_in_a_ring_of_objects_shadows_every_direction(renderer):
    ring = [clshade.Object(mesh=clshade.sphere(0.4, 32, 16),
                           translate=(2 * np.cos(a), 0.6, 2 * np.sin(a)), material=GREY)
            for a in np.radians(np.arange(0, 360, 45))]
    light = clshade.Light(type="point", position=(0.0, 1.0, 0.0), shadows=True)
    scene = shadow_scene([clshade.Object(mesh=clshade.plane(16.0), material=GREY), *ring],
                         light, clshade.Camera(position=(0.0, 14.0, 0.01), target=(0, 0, 0),
                                               fov=50), size=512)
    vis = renderer.render_float(scene)[..., 0]
    stage = next(s for s in renderer.stages if s.name.startswith("shadow["))
    assert "cube of 6 faces" in stage.detail
    angles = np.radians(np.arange(0, 360, 45))  # 45-degree ones fall on the cube's seams
    behind = [[5 * np.cos(a), 0.0, 5 * np.sin(a)] for a in angles]  # light -> centre -> plane
    between = [[5 * np.cos(a), 0.0, 5 * np.sin(a)] for a in angles + np.radians(22.5)]
    for pts, lit in ((behind, False), (between, True)):
        y, x = world_to_pixel(scene, pts)
        assert ((vis[y, x] > 0.5) == lit).all(), vis[y, x]
    y, x = world_to_pixel(scene, [[0.2, 0.0, 0.3]])  # right under the light
    assert vis[y[0], x[0]] == 1.0


def test_pcss_penumbra_widens_with_occluder_distance(renderer):
    low = clshade.Object(mesh=clshade.cube(1.0), scale=(1.0, 0.02, 1.0), translate=(-1.0, 0.3, 0),
                         material=GREY)
    high = clshade.Object(mesh=clshade.cube(1.0), scale=(1.0, 0.02, 1.0), translate=(1.0, 1.5, 0),
                          material=GREY)
    light = clshade.Light(type="spot", position=(0, 4.0, 0), direction=(0, -1, 0), shadows=True,
                          outer_cone=50, inner_cone=49, light_size=0.5)
    scene = shadow_scene([clshade.Object(mesh=clshade.plane(10.0), material=GREY), low, high],
                         light, clshade.Camera(position=(0, 6.0, 0.01), target=(0, 0, 0), fov=50),
                         filt="pcss", size=1024)
    vis = renderer.render_float(scene)[..., 0]

    def width(x0, x1):  # penumbra width along the x axis at z = 0, in world units
        xs = np.linspace(x0, x1, 400)
        y, px = world_to_pixel(scene, np.c_[xs, np.zeros_like(xs), np.zeros_like(xs)])
        v = vis[y, px]
        soft = (v > 0.05) & (v < 0.95)
        return soft.sum() * (xs[1] - xs[0])

    # the shadows' outer edges: low square's at x = -1.5 * 4/3.7, high square's at 1.5 * 4/2.5
    w_low, w_high = width(-2.2, -1.2), width(1.9, 3.3)
    # analytic penumbra widths: size * (d_r - d_b) / d_b = 0.5*0.3/3.7 and 0.5*1.5/2.5
    assert w_high > 3 * w_low and 0.15 < w_high < 0.6, (w_low, w_high)


# ------------------------------------------------------------------ stages and the map API

def test_no_shadow_stage_when_no_light_casts(renderer):
    scene = sphere_over_plane("pcf16")
    assert any(s.name.startswith("shadow[") for s in renderer.plan(scene))
    off = dataclasses.replace(scene, lights=[dataclasses.replace(scene.lights[0],
                                                                 shadows=False)])
    renderer.render(off)
    assert not any(s.name.startswith("shadow[") for s in renderer.stages)
    assert "SHADOW_MASK" not in next(s for s in renderer.stages if s.name == "shade").defines
    nobody = dataclasses.replace(scene, objects=[dataclasses.replace(o, receive_shadows=False)
                                                 for o in scene.objects])
    assert not any(s.name.startswith("shadow[") for s in renderer.plan(nobody))


def test_shadow_map_depth_is_the_distance_along_the_light(renderer):
    light = clshade.Light(type="spot", position=(0.0, 3.0, 0.0), direction=(0, -1, 0),
                          shadows=True, outer_cone=30, shadow_map_size="96x64")
    scene = shadow_scene([clshade.Object(mesh=clshade.plane(40.0), material=GREY)], light,
                         clshade.Camera(position=(0, 5, 5)))
    sm = renderer.shadow_maps(scene)[0]
    assert sm.depth.shape == (1, 64, 96)
    assert np.isfinite(sm.linear).all()  # the plane fills the cone
    np.testing.assert_allclose(sm.linear, 3.0, rtol=1e-4)


def test_gouraud_and_flat_take_shadows_too(renderer):
    for mode in ("gouraud", "flat"):
        scene = dataclasses.replace(sphere_over_plane("hard"), render=dataclasses.replace(
            sphere_over_plane("hard").render, shading=mode))
        scene = dataclasses.replace(scene, objects=[dataclasses.replace(
            scene.objects[0], mesh=clshade.plane(12.0, 48)), scene.objects[1]])
        img = renderer.render_float(scene)[..., 0]
        on_plane, delta = ellipse_reference()
        assert img[on_plane & (delta < -0.3)].mean() < 0.2
        assert img[on_plane & (delta > 0.3)].mean() > 0.3
