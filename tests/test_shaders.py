"""User shaders: a pixel shader in place of the lighting equation, a vertex shader before the
model-view transform; both compiled into clshade's kernels from a file the scene names."""

import dataclasses

import numpy as np
import reference as ref

import clshade
from clshade.apps.cli import main

W, H = 128, 96


def toon_reference(P, N, eye, mat, light, ambient):
    """scenes/shaders/toon.cl in numpy, for a directional light."""
    V = np.asarray(eye, float) - P
    V /= np.maximum(np.linalg.norm(V, axis=-1, keepdims=True), 1e-12)
    L = -np.asarray(light["direction"], float)
    L /= np.linalg.norm(L)
    ndl = N @ L
    band = np.ceil(ndl * 3.0) / 3.0
    R = 2 * ndl[..., None] * N - L
    hi = ((R * V).sum(-1) > 0.95) & (ndl > 0)
    c = (np.asarray(mat["ambient"]) * ambient
         + np.where(ndl > 0, band, 0)[..., None] * np.asarray(mat["diffuse"]) * light["diffuse"]
         + hi[..., None] * np.asarray(mat["specular"]) * light["specular"])
    return np.clip(c, 0, 1), ndl, (R * V).sum(-1)


def test_pixel_shader_replaces_the_equation(renderer, root):
    eye = (0.0, 0.5, 4.0)
    light = dict(type="directional", direction=(-0.4, -0.6, -1.0), diffuse=(1.0, 0.9, 0.8),
                 specular=(1.0, 1.0, 1.0))
    mat = dict(ambient=(0.2, 0.1, 0.1), diffuse=(0.8, 0.3, 0.2), specular=(0.9, 0.9, 0.9),
               emission=(0, 0, 0), shininess=20.0)
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=W, height=H,
                                      pixel_shader=str(root / "scenes/shaders/toon.cl")),
        camera=clshade.Camera(position=eye, target=(0, 0, 0), fov=40), ambient=(0.3, 0.3, 0.3),
        lights=[clshade.Light(**light)],
        objects=[clshade.Object(mesh=clshade.sphere(1.0, 192, 96),
                                material=clshade.Material(**mat))])
    got = renderer.render(scene).astype(int)
    assert "pixel shader toon.cl" in str(next(s for s in renderer.stages if s.name == "shade"))
    dirs = ref.camera_rays(eye, (0, 0, 0), (0, 1, 0), 40, W, H)
    t, closest = ref.hit_sphere(np.asarray(eye), dirs, np.zeros(3), 1.0)
    P = np.asarray(eye) + dirs * np.where(np.isfinite(t), t, 0)[..., None]
    N = P / np.maximum(np.linalg.norm(P, axis=-1, keepdims=True), 1e-12)
    want, ndl, rv = toon_reference(P, N, eye, mat, light, np.array([0.3, 0.3, 0.3]))
    # away from the silhouette, the bands' edges and the highlight's edge
    ok = (np.isfinite(t) & (closest < 0.97) & (np.abs(ndl * 3 - np.rint(ndl * 3)) > 0.05)
          & (np.abs(rv - 0.95) > 0.01))
    assert ok.sum() > 2000
    assert np.abs(got - np.rint(want * 255))[ok].max() <= 1
    # flat bands: far fewer distinct colours than Phong shading gives
    plain = renderer.render(dataclasses.replace(
        scene, render=dataclasses.replace(scene.render, pixel_shader=None)))
    lit = np.isfinite(t)
    assert len(np.unique(got[lit], axis=0)) < 0.2 * len(np.unique(plain[lit], axis=0))


def test_vertex_shader_moves_the_ground_in_time(renderer, root):
    scene = clshade.load_scene(root / "scenes" / "wave.toml")
    scene = dataclasses.replace(scene, render=dataclasses.replace(scene.render, width=W,
                                                                  height=H))
    inv_view = np.linalg.inv(scene.camera.view())
    for t in (0.0, 0.3):
        g = renderer.gbuffer(scene, time=t)
        ground = g.object == 0
        world = g.position[ground] @ inv_view[:3, :3].T + inv_view[:3, 3]
        want = 0.15 * np.sin(2.0 * (world[:, 0] - 1.5 * t))
        assert ground.mean() > 0.5
        assert np.abs(world[:, 1] - want).max() < 3e-3, np.abs(world[:, 1] - want).max()
    assert "vertex shader wave.cl" in str(renderer.stages[0])
    a, b = renderer.render(scene, time=0.0), renderer.render(scene, time=0.3)
    assert not np.array_equal(a, b)
    # the light's shadow pass runs the shader too: its map moves with the waves
    ma = renderer.shadow_maps(scene, time=0.0)[0].depth
    mb = renderer.shadow_maps(scene, time=0.3)[0].depth
    assert not np.array_equal(ma, mb)


def test_an_edited_shader_is_rebuilt(renderer, tmp_path, root):
    src = (root / "scenes/shaders/toon.cl").read_text()
    path = tmp_path / "mine.cl"
    path.write_text(src)
    scene = clshade.load_scene(root / "scenes" / "toon.toml")
    scene = dataclasses.replace(scene, render=dataclasses.replace(
        scene.render, width=64, height=36, pixel_shader=str(path)))
    a = renderer.render(scene)
    path.write_text(src.replace("#define BANDS 3.0f", "#define BANDS 2.0f"))
    b = renderer.render(scene)
    assert not np.array_equal(a, b)


def test_shader_errors_name_the_users_file_and_line(tmp_path, capsys, root):
    bad = tmp_path / "broken.cl"
    bad.write_text("float3 pixel_shader(const float3 P, const float3 N, const Material m,\n"
                   "    __global const Light *lights, const int num_lights, const float3 a,\n"
                   "    __global const ShadowFace *f, __global const float *atlas, float rot)\n"
                   "{\n    return undefined_thing;\n}\n")
    text = (root / "scenes" / "toon.toml").read_text().replace('"shaders/toon.cl"',
                                                               f'"{bad}"')
    scene = tmp_path / "s.toml"
    scene.write_text(text)
    out = tmp_path / "o.png"
    assert main(["render", str(scene), "-o", str(out), "--size", "32x24"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "broken.cl:5" in err and "undefined_thing" in err, err
    assert not out.exists()
    scene.write_text(text.replace(f'"{bad}"', '"nope.cl"'))
    assert main(["render", str(scene), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "render.pixel_shader" in err and "no such shader file" in err
