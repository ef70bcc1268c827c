"""The scene format and mesh loading."""

import numpy as np
import pytest
import trimesh

import clshade

FULL = """
[render]
width = 64
height = 40
background = [0.1, 0.2, 0.3]
shading = "blinn"
supersample = 2
srgb = true
cull = "back"

[camera]
position = [0.0, 2.0, 6.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 45.0
near = 0.1
far = 100.0

[ambient]
color = [0.2, 0.2, 0.2]

[[lights]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
ambient = [0.0, 0.0, 0.0]
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]
attenuation = [1.0, 0.0, 0.0]
inner_cone = 20.0
outer_cone = 30.0

[[objects]]
name = "ball"
mesh = { type = "sphere", radius = 0.5, segments = 24, rings = 12 }
translate = [0.0, 0.5, 0.0]
rotate = [0.0, 0.0, 0.0]
scale = [1.0, 2.0, 1.0]
[objects.material]
ambient = [0.2, 0.2, 0.2]
diffuse = [0.8, 0.8, 0.8]
specular = [1.0, 1.0, 1.0]
emission = [0.0, 0.0, 0.0]
shininess = 32.0

[[objects]]
mesh = "cube"
"""


def test_every_documented_key_loads(tmp_path):
    p = tmp_path / "full.toml"
    p.write_text(FULL)
    s = clshade.load_scene(p)
    assert (s.render.width, s.render.height, s.render.shading) == (64, 40, "blinn")
    assert s.render.srgb and s.render.supersample == 2 and s.render.cull == "back"
    assert s.lights[0].type == "spot" and s.lights[0].outer_cone == 30.0
    assert s.objects[0].scale == (1.0, 2.0, 1.0) and s.objects[0].name == "ball"
    assert s.objects[0].mesh.triangle_count == 24 * 12 * 2 - 2 * 24
    assert s.ambient == (0.2, 0.2, 0.2)


def test_python_api_builds_the_same_scene(renderer, tmp_path):
    p = tmp_path / "full.toml"
    p.write_text(FULL)
    from_file = clshade.load_scene(p)
    built = clshade.Scene(
        render=clshade.RenderSettings(width=64, height=40, background=(0.1, 0.2, 0.3),
                                      shading="blinn", supersample=2, srgb=True, cull="back"),
        camera=clshade.Camera(position=(0, 2, 6)),
        ambient=(0.2, 0.2, 0.2),
        lights=[clshade.Light(type="spot", position=(0, 4, 0), direction=(0, -1, 0))],
        objects=[clshade.Object(mesh=clshade.sphere(0.5, 24, 12), translate=(0, 0.5, 0),
                                scale=(1, 2, 1)),
                 clshade.Object(mesh=clshade.cube())])
    a, b = renderer.render(from_file), renderer.render(built)
    assert a.shape == (40, 64, 3) and a.std() > 5
    assert a.tobytes() == b.tobytes()


def test_render_overrides_follow_precedence(renderer):
    scene = clshade.Scene(render=clshade.RenderSettings(width=20, height=10),
                          objects=[clshade.Object(mesh=clshade.cube())])
    assert renderer.render(scene).shape == (10, 20, 3)
    assert renderer.render(scene, width=30, height=12).shape == (12, 30, 3)
    assert clshade.Renderer(16, 8).render(scene).shape == (8, 16, 3)


@pytest.mark.parametrize("name", ["sphere", "cube", "plane", "torus", "cylinder"])
def test_primitives_are_consistently_wound(name):
    m = clshade.primitive(name)
    p = m.positions.astype(float)
    f = m.faces
    fn = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    assert (np.linalg.norm(fn, axis=1) > 0).all()  # no degenerate faces
    assert ((fn * m.normals[f].sum(1)).sum(1) > 0).all()  # outward = counter-clockwise


def test_obj_keeps_its_normals(tmp_path):
    p = tmp_path / "tri.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0.3 0 0.954\nvn 0.3 0 0.954\nvn 0.3 0 0.954\n"
                 "f 1//1 2//2 3//3\n")
    m = clshade.load_mesh(p)
    np.testing.assert_allclose(m.normals, [[0.3, 0, 0.954]] * 3, atol=1e-6)


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".glb", ".obj"])
def test_mesh_files_without_normals_get_smooth_ones(tmp_path, suffix):
    ico = trimesh.creation.icosphere(subdivisions=2)
    p = tmp_path / f"ico{suffix}"
    kw = {"include_normals": False} if suffix == ".obj" else {}
    data = ico.export(file_type=suffix[1:], **kw)
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    m = clshade.load_mesh(p)
    assert m.triangle_count == len(ico.faces)
    radial = m.positions / np.linalg.norm(m.positions, axis=1, keepdims=True)
    # smooth (welded) normals point nearly radially on an icosphere; flat ones would not
    cos = (m.normals * radial).sum(1)
    assert cos.min() > 0.98, cos.min()


def test_scene_with_mesh_file_renders(renderer, tmp_path):
    trimesh.creation.icosphere(subdivisions=3).export(tmp_path / "ball.stl")
    (tmp_path / "s.toml").write_text('[render]\nwidth = 48\nheight = 32\n'
                                     '[[lights]]\ntype = "directional"\n'
                                     '[[objects]]\nmesh = "ball.stl"\n')
    img = renderer.render(clshade.load_scene(tmp_path / "s.toml"))
    assert img.std() > 10
