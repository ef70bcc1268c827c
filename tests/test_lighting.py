"""Lighting: renders against the lighting equation evaluated in numpy on ray-cast surfaces."""

import numpy as np
import pytest
import reference as ref

import clshade

W, H = 160, 120
EYE, TARGET, UP, FOV = (0.3, 0.4, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 40.0
MAT = dict(ambient=(0.2, 0.1, 0.1), diffuse=(0.7, 0.5, 0.3), specular=(0.9, 0.9, 0.9),
           emission=(0.02, 0.03, 0.0), shininess=20.0)
AMBIENT = (0.15, 0.15, 0.2)
LIGHTS = {
    "directional": dict(type="directional", direction=(-0.5, -0.6, -1.0), diffuse=(1, 1, 1),
                        specular=(1, 1, 1), ambient=(0.05, 0.05, 0.05)),
    "point": dict(type="point", position=(2.0, 1.5, 3.0), diffuse=(1.0, 0.9, 0.8),
                  specular=(1, 1, 1), attenuation=(0.6, 0.1, 0.02)),
    "spot": dict(type="spot", position=(0.5, 0.8, 3.0), direction=(-0.1, -0.25, -1.0),
                 diffuse=(1, 1, 1), specular=(1, 1, 1), attenuation=(1.0, 0.05, 0.0),
                 inner_cone=8.0, outer_cone=16.0),
}


def sphere_scene(lights, mesh=None, shading="phong", material=MAT):
    return clshade.Scene(
        render=clshade.RenderSettings(width=W, height=H, shading=shading),
        camera=clshade.Camera(position=EYE, target=TARGET, up=UP, fov=FOV),
        ambient=AMBIENT,
        lights=[clshade.Light(**lt) for lt in lights],
        objects=[clshade.Object(mesh=mesh or clshade.sphere(1.0, 256, 128),
                                material=clshade.Material(**material))])


def sphere_reference(lights, model="phong", material=MAT):
    dirs = ref.camera_rays(EYE, TARGET, UP, FOV, W, H)
    t, closest = ref.hit_sphere(EYE, dirs, np.zeros(3), 1.0)
    P = np.asarray(EYE) + dirs * np.where(np.isfinite(t), t, 0)[..., None]
    N = P / np.linalg.norm(P, axis=-1, keepdims=True)
    img = ref.phong(P, N, EYE, material, lights, AMBIENT, model)
    inside = closest < 0.97  # away from the silhouette
    return np.rint(img * 255), inside


def compare(renderer, lights, model="phong", shading="phong", material=MAT):
    got = renderer.render(sphere_scene(lights, shading=shading, material=material)).astype(float)
    want, inside = sphere_reference(lights, model, material)
    return np.abs(got - want)[inside], got, want, inside


@pytest.mark.parametrize("kind", ["directional", "point", "spot"])
def test_sphere_under_each_light_matches_the_equation(renderer, kind, out_dir):
    err, got, want, inside = compare(renderer, [LIGHTS[kind]])
    assert want[inside].max() > 150  # lit, with a highlight
    assert err.max() <= 3, f"max error {err.max()} steps"
    assert err.mean() < 0.6


def test_blinn_matches_the_half_vector_equation(renderer):
    err, *_ = compare(renderer, [LIGHTS["point"]], model="blinn", shading="blinn")
    assert err.max() <= 3


def test_three_lights_together(renderer):
    err, *_ = compare(renderer, list(LIGHTS.values()))
    assert err.max() <= 3


@pytest.mark.parametrize("mode", ["ambient", "diffuse", "specular"])
def test_single_term_modes_show_one_term(renderer, mode):
    zero = (0.0, 0.0, 0.0)
    mat = dict(MAT)
    if mode != "ambient":
        mat["ambient"], mat["emission"] = zero, zero
    if mode != "diffuse":
        mat["diffuse"] = zero
    if mode != "specular":
        mat["specular"] = zero
    lights = [LIGHTS["directional"]]
    got = renderer.render(sphere_scene(lights, shading=mode)).astype(float)
    want, inside = sphere_reference(lights, material=mat)
    assert np.abs(got - want)[inside].max() <= 3
    if mode != "ambient":
        assert want[inside].max() > 100


def test_plane_under_spot_light(renderer):
    eye, target = (0.0, 3.0, 4.0), (0.0, 0.0, -0.5)
    spot = dict(type="spot", position=(0.3, 2.5, 0.0), direction=(0.0, -1.0, -0.3),
                diffuse=(1, 1, 1), specular=(0.8, 0.8, 0.8), attenuation=(0.5, 0.1, 0.05),
                inner_cone=15.0, outer_cone=30.0)
    mat = dict(ambient=(0.1, 0.1, 0.1), diffuse=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5),
               emission=(0, 0, 0), shininess=12.0)
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=W, height=H),
        camera=clshade.Camera(position=eye, target=target, fov=60),
        ambient=(0.1, 0.1, 0.1), lights=[clshade.Light(**spot)],
        objects=[clshade.Object(mesh=clshade.plane(40.0), material=clshade.Material(**mat))])
    got = renderer.render(scene).astype(float)
    dirs = ref.camera_rays(eye, target, (0, 1, 0), 60, W, H)
    t = ref.hit_plane_y(np.asarray(eye), dirs, 0.0)
    P = np.asarray(eye) + dirs * np.where(np.isfinite(t), t, 0)[..., None]
    hit = np.isfinite(t) & (np.abs(P[..., 0]) < 19.5) & (np.abs(P[..., 2]) < 19.5)
    N = np.broadcast_to([0.0, 1.0, 0.0], P.shape)
    want = np.rint(ref.phong(P, N, eye, mat, [spot], (0.1, 0.1, 0.1)) * 255)
    err = np.abs(got - want)[hit]
    assert want[hit].max() > 150 and want[hit].min() < 40  # the cone's edge is in view
    assert err.max() <= 2, f"max error {err.max()}"


def test_gouraud_misses_highlights_between_vertices(renderer):
    coarse = clshade.sphere(1.0, 12, 6)
    lights = [LIGHTS["point"]]
    mat = dict(MAT, shininess=80.0)
    phong = renderer.render(sphere_scene(lights, coarse, "phong", mat)).astype(float)
    gouraud = renderer.render(sphere_scene(lights, coarse, "gouraud", mat)).astype(float)
    obj = renderer.gbuffer(sphere_scene(lights, coarse, "phong", mat)).object >= 0
    diff = np.abs(phong - gouraud).max(-1)[obj]
    assert diff.max() > 60, "Gouraud should lose the highlight that falls inside a face"
    assert phong.max() > gouraud.max() + 30


def test_flat_shading_gives_each_face_one_colour(renderer):
    scene = sphere_scene([LIGHTS["point"]], clshade.sphere(1.0, 16, 8), "flat")
    img = renderer.render(scene)
    tri = renderer.gbuffer(scene).triangle
    faces = np.unique(tri[tri >= 0])
    assert len(faces) > 50
    for f in faces:
        colours = img[tri == f]
        assert (colours == colours[0]).all()
    assert len({tuple(img[tri == f][0]) for f in faces}) > 20  # and faces differ


def test_srgb_output_encodes_the_linear_image(renderer):
    scene = sphere_scene([LIGHTS["directional"]], clshade.sphere(1.0, 64, 32))
    lin = renderer.render_float(scene)
    enc = renderer.render_float(scene, srgb=True)
    want = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055)
    np.testing.assert_allclose(enc, want, atol=2e-6)


def test_supersampling_averages_the_sample_grid(renderer):
    scene = sphere_scene([LIGHTS["directional"]], clshade.sphere(1.0, 64, 32))
    small = renderer.render_float(scene, supersample=2)
    big = renderer.render_float(scene, width=2 * W, height=2 * H)
    box = big.reshape(H, 2, W, 2, 3).mean((1, 3))
    np.testing.assert_allclose(small, box, atol=1e-6)
