"""Hard cases of the foundation: near-plane clipping, depth precision, far coordinates,
degenerate triangles, zero-length normals."""

import numpy as np
import reference as ref

import clshade

W, H = 128, 96
MAT = clshade.Material(ambient=(0.3, 0.3, 0.3), diffuse=(0.7, 0.7, 0.7), specular=(0, 0, 0))
SUN = clshade.Light(type="directional", direction=(0.3, -1.0, -0.2))


def finite_gbuffer(g):
    for a in (g.depth, g.normal, g.position):
        assert np.isfinite(a).all()


def test_ground_plane_passing_behind_the_camera(renderer):
    """The plane's triangles cross the near plane and extend behind the eye: clipped, no
    holes, the horizon where rays say it is."""
    eye, target = (0.0, 1.0, 0.0), (0.0, 0.7, -5.0)
    ground = clshade.Object(mesh=clshade.plane(400.0, 2), material=MAT)
    scene = clshade.Scene(render=clshade.RenderSettings(width=W, height=H),
                          camera=clshade.Camera(position=eye, target=target, fov=70,
                                                near=0.05, far=1000),
                          lights=[SUN], objects=[ground])
    g = renderer.gbuffer(scene)
    finite_gbuffer(g)
    dirs = ref.camera_rays(eye, target, (0, 1, 0), 70, W, H)
    t = ref.hit_plane_y(np.asarray(eye), dirs, 0.0)
    P = np.asarray(eye) + dirs * np.where(np.isfinite(t), t, 0)[..., None]
    want = np.isfinite(t) & (np.abs(P[..., 0]) < 200) & (np.abs(P[..., 2]) < 200) & (t < 1000)
    got = g.object >= 0
    assert want.sum() > 0.3 * want.size
    # identical away from the horizon row, where the two sample the plane's far edge
    horizon = np.abs(dirs[..., 1]) < 0.01
    assert ((got != want) & ~horizon).sum() == 0
    assert (g.object[-1] == 0).all()  # the bottom row, right in front of the eye


def test_far_near_ratio_of_a_million_keeps_the_nearer_surface(renderer):
    """near 0.01, far 10^4; two parallel quads at distance 1000 and 1000.5: the nearer wins
    at every pixel."""
    near_quad = clshade.Object(mesh=clshade.plane(800.0), rotate=(90, 0, 0),
                               translate=(0, 0, -1000.0), material=MAT)
    far_quad = clshade.Object(mesh=clshade.plane(1600.0), rotate=(90, 0, 0),
                              translate=(0, 0, -1000.5), material=MAT)
    for order in ((near_quad, far_quad), (far_quad, near_quad)):
        scene = clshade.Scene(render=clshade.RenderSettings(width=W, height=H),
                              camera=clshade.Camera(position=(0, 0, 0), target=(0, 0, -1),
                                                    fov=30, near=0.01, far=1e4),
                              lights=[SUN], objects=list(order))
        g = renderer.gbuffer(scene)
        finite_gbuffer(g)
        near_index = order.index(near_quad)
        assert (g.object == near_index).all()
        np.testing.assert_allclose(-g.position[..., 2], 1000.0, rtol=2e-6)


def test_coordinates_offset_by_ten_thousand_render_the_same(renderer):
    def scene(offset):
        o = np.asarray(offset, float)
        return clshade.Scene(
            render=clshade.RenderSettings(width=W, height=H),
            camera=clshade.Camera(position=tuple(o + (0.0, 1.0, 4.0)), target=tuple(o)),
            lights=[clshade.Light(type="point", position=tuple(o + (2.0, 3.0, 2.0)))],
            objects=[clshade.Object(mesh=clshade.sphere(1.0, 64, 32), translate=tuple(o),
                                    material=clshade.Material()),
                     clshade.Object(mesh=clshade.plane(6.0), translate=tuple(o + (0, -1, 0)),
                                    material=MAT)])
    base = renderer.render(scene((0, 0, 0))).astype(int)
    far = renderer.render(scene((1e4, -1e4, 1e4))).astype(int)
    diff = np.abs(base - far)
    assert diff.max() <= 2, diff.max()
    assert (diff > 0).mean() < 0.02


def test_degenerate_and_zero_area_triangles_draw_nothing_and_no_nan(renderer):
    p = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0],   # collinear
                  [0, 1, 0], [0, 1, 0], [0, 1, 0],   # one point
                  [-1, -1, 0], [1, -1, 0], [-1, -1, 0]], float)  # repeated vertex
    mesh = clshade.Mesh(p, np.zeros_like(p), np.arange(9).reshape(3, 3))
    scene = clshade.Scene(render=clshade.RenderSettings(width=W, height=H),
                          camera=clshade.Camera(position=(0.5, 0.3, 3), target=(0.5, 0, 0)),
                          lights=[SUN], objects=[clshade.Object(mesh=mesh, material=MAT)])
    g = renderer.gbuffer(scene)
    finite_gbuffer(g)
    assert (g.object == -1).all()
    assert np.isfinite(renderer.render_float(scene)).all()


def test_zero_length_normals_fall_back_to_the_face_normal(renderer):
    m = clshade.sphere(1.0, 32, 16)
    zero = clshade.Mesh(m.positions, np.zeros_like(m.normals), m.faces)
    nan = np.array(m.normals)
    nan[::3] = np.nan
    with_nan = clshade.Mesh(m.positions, nan, m.faces)
    for mesh in (with_nan, zero):
        scene = clshade.Scene(render=clshade.RenderSettings(width=W, height=H),
                              camera=clshade.Camera(position=(0, 0, 4)), lights=[SUN],
                              objects=[clshade.Object(mesh=mesh, material=MAT)])
        g = renderer.gbuffer(scene)
        finite_gbuffer(g)
        hit = g.object >= 0
        assert hit.sum() > 1000
        np.testing.assert_allclose(np.linalg.norm(g.normal[hit], axis=-1), 1.0, atol=1e-5)
    # all-zero normals: every pixel got its (front) face's normal, which faces the eye
    assert ((g.normal[hit] * -g.position[hit]).sum(-1) > 0).all()


def test_triangle_far_larger_than_the_screen_is_clipped_not_lost(renderer):
    big = clshade.Mesh(np.array([[-1e5, -1e5, -5], [1e5, -1e5, -5], [0, 1e5, -5]], float),
                       np.tile([0.0, 0.0, 1.0], (3, 1)), [[0, 1, 2]])
    scene = clshade.Scene(render=clshade.RenderSettings(width=W, height=H),
                          camera=clshade.Camera(position=(0, 0, 0), target=(0, 0, -1),
                                                far=1e3),
                          lights=[SUN], objects=[clshade.Object(mesh=big, material=MAT)])
    g = renderer.gbuffer(scene)
    assert (g.object == 0).all()
    np.testing.assert_allclose(g.position[..., 2], -5.0, rtol=1e-5)


def test_empty_scene_renders_the_background(renderer):
    scene = clshade.Scene(render=clshade.RenderSettings(width=40, height=30,
                                                        background=(0.2, 0.4, 0.6)))
    img = renderer.render(scene)
    assert (img == np.rint(np.array([0.2, 0.4, 0.6]) * 255)).all()
