"""What files and transforms say about surfaces: mirrored transforms wind their triangles
the other way (culling, two-sided lighting and shadows stay right)."""

import numpy as np
import pytest

import clshade


def _sheared_box() -> clshade.Mesh:
    """A box leaning over in x: no mirror symmetry, so a mirror shows."""
    b = clshade.cube(1.0)
    p = b.positions.astype(float).copy()
    p[:, 0] += 0.6 * p[:, 1]
    n = b.normals.astype(float).copy()
    n[:, 1] -= 0.6 * n[:, 0]  # the shear's inverse transpose
    return clshade.Mesh(p, n / np.linalg.norm(n, axis=1, keepdims=True), b.faces, "leaning")


def _mirrored_by_hand(m: clshade.Mesh) -> clshade.Mesh:
    p, n = m.positions.astype(float).copy(), m.normals.astype(float).copy()
    p[:, 0] *= -1
    n[:, 0] *= -1
    return clshade.Mesh(p, n, m.faces[:, [0, 2, 1]].astype(np.int64), m.name)


def _scene(obj: clshade.Object) -> clshade.Scene:
    return clshade.Scene(
        render=clshade.RenderSettings(width=96, height=64, shadow_map_size=128),
        camera=clshade.Camera(position=(0.8, 1.5, 4.0), target=(0.0, 0.3, 0.0)),
        lights=[clshade.Light(type="spot", position=(-1.5, 3.0, 1.5),
                              direction=(0.5, -1.0, -0.4), shadows=True)],
        objects=[obj, clshade.Object(mesh=clshade.plane(6.0), translate=(0, -0.5, 0))])


@pytest.mark.parametrize("cull", ["none", "back"])
def test_a_mirroring_scale_renders_the_mirrored_mesh(renderer, cull):
    m = _sheared_box()
    by_scale = _scene(clshade.Object(mesh=m, scale=(-1.0, 1.0, 1.0)))
    by_hand = _scene(clshade.Object(mesh=_mirrored_by_hand(m)))
    a = renderer.render_frame(by_scale, cull=cull, want_gbuffer=True)
    b = renderer.render_frame(by_hand, cull=cull, want_gbuffer=True)
    assert np.array_equal(a.image, b.image)
    assert np.array_equal(a.gbuffer.triangle, b.gbuffer.triangle)
    box = a.gbuffer.object == 0
    assert box.mean() > 0.05 and a.image[box].mean() > 20  # lit, not black
    plain = renderer.render(_scene(clshade.Object(mesh=m)), cull=cull)
    assert not np.array_equal(plain, a.image)  # the mirror shows


def test_mirrored_is_the_sign_of_the_determinant():
    m = clshade.cube()
    assert clshade.Object(mesh=m, scale=(-1, 2, 3)).mirrored
    assert not clshade.Object(mesh=m, scale=(-1, -1, 3)).mirrored
    assert clshade.Object(mesh=m, scale=-2.0).mirrored
    assert not clshade.Object(mesh=m).mirrored


def test_a_mirroring_gltf_node_keeps_the_faces_outward(tmp_path):
    import trimesh

    box = trimesh.creation.box()
    scene = trimesh.Scene()
    scene.add_geometry(box, transform=np.diag([-1.0, 1.0, 1.0, 1.0]))
    scene.export(tmp_path / "mirrored.glb")
    m = clshade.load_mesh(tmp_path / "mirrored.glb")
    p = m.positions.astype(float)[m.faces]
    outward = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]),
                        p.mean(axis=1))
    assert m.triangle_count == 12 and (outward > 0).all()


# ------------------------------------------------------------------ normals where a file has none

def _stl(tmp_path, mesh, name):
    p = tmp_path / name
    mesh.export(p)
    return p


def test_an_stl_cube_stays_flat_and_a_sphere_smooth(tmp_path):
    import trimesh

    cube = clshade.load_mesh(_stl(tmp_path, trimesh.creation.box(), "cube.stl"))
    assert len(cube.positions) == 24  # four corners a face: creased at every edge
    p = cube.positions.astype(float)[cube.faces]
    face_n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    face_n /= np.linalg.norm(face_n, axis=1, keepdims=True)
    for k in range(3):  # every corner's normal is its face's
        np.testing.assert_allclose(cube.normals[cube.faces[:, k]], face_n, atol=1e-6)
    ball = clshade.load_mesh(_stl(tmp_path, trimesh.creation.icosphere(3), "ball.stl"))
    radial = ball.positions / np.linalg.norm(ball.positions, axis=1, keepdims=True)
    assert len(ball.positions) == 642  # welded: no crease on a fine sphere
    assert np.einsum("ij,ij->i", ball.normals, radial).min() > 0.995


def test_smooth_angle_from_flat_to_round(tmp_path):
    import trimesh

    path = _stl(tmp_path, trimesh.creation.box(), "cube.stl")
    assert len(clshade.load_mesh(path, smooth_angle=180).positions) == 8  # the old pillow
    assert len(clshade.load_mesh(path, smooth_angle=0).positions) == 36  # every triangle
    scene = tmp_path / "s.toml"
    scene.write_text('[[objects]]\nmesh = { file = "cube.stl", smooth_angle = 180 }\n'
                     '[[objects]]\nmesh = "cube.stl"\nsmooth_angle = 10\n'
                     '[[objects]]\nmesh = "cube.stl"\n')
    s = clshade.load_scene(scene)
    assert [len(o.mesh.positions) for o in s.objects] == [8, 24, 24]
    bad = tmp_path / "bad.toml"
    bad.write_text('[[objects]]\nmesh = "sphere"\nsmooth_angle = 30\n')
    with pytest.raises(clshade.SceneError, match="applies to mesh files"):
        clshade.load_scene(bad)
    bad.write_text('[[objects]]\nmesh = { file = "cube.stl", smooth_angle = 200 }\n')
    with pytest.raises(clshade.SceneError, match="smooth_angle"):
        clshade.load_scene(bad)


def test_a_files_own_normals_are_kept(tmp_path):
    (tmp_path / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0.6 0 0.8\nvn 0 0.6 0.8\n"
                                      "vn 0 0 1\nf 1//1 2//2 3//3\n")
    m = clshade.load_mesh(tmp_path / "tri.obj")
    np.testing.assert_allclose(m.normals, [[0.6, 0, 0.8], [0, 0.6, 0.8], [0, 0, 1]], atol=1e-6)


def test_an_stl_cube_renders_flat_faces(tmp_path, renderer):
    import trimesh

    _stl(tmp_path, trimesh.creation.box(), "cube.stl")
    scene = tmp_path / "s.toml"
    scene.write_text("""[render]
width = 96
height = 72
[camera]
position = [2.5, 2.0, 3.0]
target = [0.0, 0.0, 0.0]
[[lights]]
type = "directional"
direction = [-0.3, -1.0, -0.5]
specular = [0.0, 0.0, 0.0]
[[objects]]
mesh = "cube.stl"
""")
    g = renderer.gbuffer(clshade.load_scene(scene))
    img = renderer.render(clshade.load_scene(scene))
    hit = g.object == 0
    faces = np.round(g.normal[hit], 3)
    kinds = np.unique(faces, axis=0)
    assert len(kinds) == 3  # three faces seen, each one normal
    for n in kinds:  # and each face one colour: flat, not a pillow
        px = img[hit][(faces == n).all(axis=1)]
        assert px.max(axis=0).astype(int).tolist() == px.min(axis=0).astype(int).tolist()


# ------------------------------------------------------------------ materials from files

def _boxes_glb(path, metallic=None, roughness=None):
    import trimesh
    from trimesh.visual.material import PBRMaterial

    sc = trimesh.Scene()
    for i, c in enumerate([(255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255)]):
        b = trimesh.creation.box()
        b.apply_translation((1.5 * i - 1.5, 0.5, 0.0))
        b.visual = trimesh.visual.TextureVisuals(material=PBRMaterial(
            name=f"m{i}", baseColorFactor=c, metallicFactor=metallic,
            roughnessFactor=roughness))
        sc.add_geometry(b, geom_name=f"box{i}")
    sc.export(path)


def test_gltf_base_colours_become_materials(tmp_path, renderer):
    _boxes_glb(tmp_path / "boxes.glb", metallic=0.0, roughness=0.5)
    (tmp_path / "s.toml").write_text("""[render]
width = 120
height = 60
[camera]
position = [0.0, 2.0, 5.0]
target = [0.0, 0.5, 0.0]
[[lights]]
type = "directional"
direction = [-0.3, -1.0, -0.6]
[[objects]]
mesh = "boxes.glb"
""")
    s = clshade.load_scene(tmp_path / "s.toml")
    assert len(s.objects) == 3  # one object per material
    for i, o in enumerate(s.objects):
        want = [0.0, 0.0, 0.0]
        want[i] = 1.0
        assert o.material.diffuse == tuple(want) and o.material.ambient == tuple(want)
        assert o.material.specular == pytest.approx((0.04, 0.04, 0.04))
        assert o.material.shininess == pytest.approx(30.0)  # 2 / 0.5^4 - 2
    g = renderer.gbuffer(s)
    img = renderer.render(s).astype(int)
    for i in range(3):
        px = img[g.object == i]
        assert len(px) > 100 and (px[:, i] > px[:, [k for k in range(3) if k != i]].max(1)).all()


def test_gltf_defaults_are_the_specs(tmp_path):
    """glTF leaves metallic and roughness at 1 when a file does not give them."""
    from clshade.scene.materials import pbr

    _boxes_glb(tmp_path / "boxes.glb")
    groups = clshade.load_mesh_groups(tmp_path / "boxes.glb")
    assert [m["diffuse"] for _, m in groups] == [(0.0, 0.0, 0.0)] * 3
    assert groups[0][1]["specular"] == (1.0, 0.0, 0.0) and groups[0][1]["shininess"] == 1.0
    assert pbr((0.5, 0.5, 0.5), 0.5, 0.0, None)["shininess"] == 10000.0  # a mirror, clamped


def test_obj_mtl_groups_and_the_scenes_precedence(tmp_path):
    (tmp_path / "quad.obj").write_text(
        "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
        "usemtl red\nf 1 2 3\nusemtl green\nf 1 3 4\n")
    (tmp_path / "quad.mtl").write_text(
        "newmtl red\nKa 0.1 0 0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 64\nKe 0.05 0 0\n"
        "newmtl green\nKd 0.1 0.8 0.1\nKs 0 0 0\nNs 10\n")
    (tmp_path / "s.toml").write_text('[[objects]]\nmesh = "quad.obj"\n'
                                     '[[objects]]\nmesh = "quad.obj"\nname = "over"\n'
                                     '[objects.material]\ndiffuse = [0.2, 0.3, 0.4]\n')
    s = clshade.load_scene(tmp_path / "s.toml")
    by_colour = sorted(s.objects[:2], key=lambda o: -o.material.diffuse[0])
    red, green = (o.material for o in by_colour)

    assert (red.ambient, red.diffuse, red.specular, red.emission, red.shininess) == (
        (0.1, 0.0, 0.0), (0.8, 0.1, 0.1), (0.5, 0.5, 0.5), (0.05, 0.0, 0.0), 64.0)
    assert green.diffuse == (0.1, 0.8, 0.1) and green.shininess == 10.0
    assert green.ambient == clshade.Material().ambient  # not in the file: the default
    for plain, over in zip(s.objects[:2], s.objects[2:], strict=True):
        assert over.material.diffuse == (0.2, 0.3, 0.4)  # the scene's key wins
        assert (over.material.specular, over.material.shininess) == (  # the file's stay
            plain.material.specular, plain.material.shininess)
    assert [o.mesh.triangle_count for o in s.objects] == [1, 1, 1, 1]
    assert s.objects[2].name.startswith("over")


# ------------------------------------------------------------------ vertex colours

def _tinted_scene(mesh, material=None, **render):
    return clshade.Scene(
        render=clshade.RenderSettings(width=80, height=60, **render),
        camera=clshade.Camera(position=(0.0, 0.5, 3.5), target=(0.0, 0.0, 0.0)),
        lights=[clshade.Light(type="directional", direction=(-0.4, -0.6, -1.0))],
        objects=[clshade.Object(mesh=mesh, material=material or clshade.Material())])


@pytest.mark.parametrize("shading", ["phong", "gouraud", "flat"])
def test_a_uniform_vertex_colour_is_the_material_times_it(renderer, shading):
    base = clshade.sphere(1.0, segments=24, rings=12)
    tint = np.array([0.5, 0.25, 1.0])  # powers of two: the products are exact in fp32
    coloured = clshade.Mesh(base.positions, base.normals, base.faces, "tinted",
                            np.tile(tint, (len(base.positions), 1)))
    m = clshade.Material()
    by_hand = clshade.Material(ambient=tuple(np.array(m.ambient) * tint),
                               diffuse=tuple(np.array(m.diffuse) * tint))
    a = renderer.render(_tinted_scene(coloured), shading=shading).astype(int)
    b = renderer.render(_tinted_scene(base, by_hand), shading=shading).astype(int)
    d = np.abs(a - b)
    if shading == "phong":  # per pixel the colour is interpolated: within an 8-bit step
        assert d.max() <= 1 and (d == 0).mean() > 0.999
    else:
        assert d.max() == 0
    assert a[..., 2].mean() > a[..., 0].mean() > a[..., 1].mean()  # blue, then red


def test_vertex_colours_are_interpolated_across_a_face(renderer):
    """A quad facing the camera and the light, red on the left, blue on the right: each
    pixel's colour is the material's diffuse times the interpolated vertex colour."""
    p = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    c = np.array([[1, 0, 0], [0, 0, 1], [0, 0, 1], [1, 0, 0]], float)
    quad = clshade.Mesh(p, n, [[0, 1, 2], [0, 2, 3]], "quad", c)
    s = clshade.Scene(
        render=clshade.RenderSettings(width=64, height=64),
        camera=clshade.Camera(position=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), fov=45.0),
        ambient=(0.0, 0.0, 0.0),
        lights=[clshade.Light(type="directional", direction=(0.0, 0.0, -1.0),
                              ambient=(0, 0, 0), specular=(0, 0, 0))],
        objects=[clshade.Object(mesh=quad, material=clshade.Material(
            ambient=(0, 0, 0), diffuse=(0.8, 0.8, 0.8), specular=(0, 0, 0)))])
    g = renderer.gbuffer(s)
    img = renderer.render_float(s)
    hit = g.object == 0
    u = (g.position[..., 0][hit] + 1.0) / 2.0  # 0 at the red edge, 1 at the blue
    want = 0.8 * np.stack([1.0 - u, np.zeros_like(u), u], axis=1)
    assert hit.mean() > 0.3 and np.abs(img[hit] - want).max() < 2.5 / 255


def test_ply_colours_are_decoded_from_srgb_and_gltf_kept_linear(tmp_path):
    import trimesh

    m = trimesh.creation.icosphere(1)
    m.visual.vertex_colors = np.tile([128, 255, 0, 255], (len(m.vertices), 1))
    m.export(tmp_path / "c.ply")
    m.export(tmp_path / "c.glb")
    ply = clshade.load_mesh(tmp_path / "c.ply").colors
    glb = clshade.load_mesh(tmp_path / "c.glb").colors
    srgb = 128 / 255
    assert ply[0] == pytest.approx([((srgb + 0.055) / 1.055) ** 2.4, 1.0, 0.0], abs=1e-6)
    assert glb[0] == pytest.approx([srgb, 1.0, 0.0], abs=1e-6)
    with pytest.raises(clshade.SceneError, match="colors must be"):
        clshade.Mesh(m.vertices, m.vertex_normals, m.faces, "bad", np.full((3, 3), 2.0))
