"""Textures against lookups done independently in numpy: a plane seen head-on (nearest
exact, bilinear to rounding, each wrap mode), a plane at a grazing angle against a
heavily supersampled reference, the maps' roles in the lighting equation, and the files
that carry textures (glTF, OBJ + MTL)."""

import math

import numpy as np
import pytest
import reference as ref
from PIL import Image
from test_bad_input import GOOD

import clshade
from clshade.scene.textures import mip_levels, texture_from_image

W, H = 96, 80
DIST = 5.0
FOV = 45.0


def _image(seed=1, size=(16, 12)):
    rng = np.random.default_rng(seed)
    return rng.integers(0, 256, (size[1], size[0], 3), dtype=np.uint8)


def _flat_scene(material: clshade.Material, filt="nearest", size=2.0, w=W, h=H, **render):
    """A plane of side ``size`` seen straight down from DIST above: u right, v up the screen.
    No lights, white global ambient, a white ambient material: the colour is the texel."""
    return clshade.Scene(
        render=clshade.RenderSettings(width=w, height=h, texture_filter=filt, **render),
        camera=clshade.Camera(position=(0.0, DIST, 0.0), target=(0.0, 0.0, 0.0),
                              up=(0.0, 0.0, -1.0), fov=FOV),
        ambient=(1.0, 1.0, 1.0), lights=[],
        objects=[clshade.Object(mesh=clshade.plane(size), material=material)])


def _pixel_uv(size=2.0, w=W, h=H, sub=1):
    """(u, v) where each (sub-)sample's ray meets the plane, and whether it does."""
    t = math.tan(math.radians(FOV) / 2)
    ys, xs = np.mgrid[0:h * sub, 0:w * sub]
    xn = ((xs + 0.5) / (w * sub)) * 2 - 1
    yn = 1 - ((ys + 0.5) / (h * sub)) * 2
    x = DIST * xn * t * (w / h)
    z = -DIST * yn * t
    u, v = x / size + 0.5, 0.5 - z / size
    inside = (np.abs(x) < size / 2) & (np.abs(z) < size / 2)
    return u, v, inside


def _snapped_uv(size=2.0, w=W, h=H):
    """(u, v) at each pixel centre interpolated over the plane's two triangles with their
    corners snapped to 1/256 pixel, as the rasteriser places them (the plane is parallel to
    the image, so 1/w is constant and the interpolation affine)."""
    mesh = clshade.plane(size)
    t = math.tan(math.radians(FOV) / 2)
    x, z = mesh.positions[:, 0].astype(float), mesh.positions[:, 2].astype(float)
    sx = (x / (DIST * t * (w / h)) * 0.5 + 0.5) * w
    sy = (0.5 + z / (DIST * t) * 0.5) * h  # screen y down; z = -DIST yn t
    sx, sy = np.rint(sx * 256) / 256, np.rint(sy * 256) / 256
    ys, xs = np.mgrid[0:h, 0:w] + 0.5
    uv = np.zeros((h, w, 2))
    inside = np.zeros((h, w), bool)
    for f in mesh.faces:
        (x0, x1, x2), (y0, y1, y2) = sx[f], sy[f]
        area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        b1 = ((xs - x0) * (y2 - y0) - (x2 - x0) * (ys - y0)) / area
        b2 = ((x1 - x0) * (ys - y0) - (xs - x0) * (y1 - y0)) / area
        b0 = 1 - b1 - b2
        hit = (b0 >= 0) & (b1 >= 0) & (b2 >= 0)
        u = b0[..., None] * mesh.uvs[f[0]] + b1[..., None] * mesh.uvs[f[1]] \
            + b2[..., None] * mesh.uvs[f[2]]
        uv[hit] = u[hit]
        inside |= hit
    return uv[..., 0], uv[..., 1], inside


def _png(tmp_path, pixels, name="tex.png"):
    p = tmp_path / name
    Image.fromarray(pixels).save(p)
    return p


@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_nearest_is_the_texel_under_each_pixel(renderer, tmp_path, wrap):
    img = _image()
    mat = clshade.Material(ambient=(1, 1, 1), diffuse=(0, 0, 0), specular=(0, 0, 0),
                           texture=str(_png(tmp_path, img)), texture_wrap=wrap,
                           uv_scale=(2.5, 1.5), uv_offset=(-0.7, -0.2))
    got = renderer.render_float(_flat_scene(mat, "nearest"))
    u, v, inside = _pixel_uv()
    u, v = u * 2.5 - 0.7, v * 1.5 - 0.2
    want = ref.texel_nearest(ref.srgb_decode(img / 255.0), u, v, wrap)
    # samples within a hair of a texel's edge may fall either side of it in float
    h, w = img.shape[:2]
    edge = np.minimum(np.abs(u * w - np.round(u * w)), np.abs((1 - v) * h - np.round((1 - v) * h)))
    keep = inside & (edge > 1e-3)
    assert keep.mean() > 0.15
    np.testing.assert_allclose(got[keep], want[keep], atol=1e-6)
    assert np.all(got[~inside & (edge > 1e-3)] == 0.0)  # the background (black)


@pytest.mark.parametrize("filt", ["bilinear", "trilinear", "anisotropic:16"])
def test_a_magnified_texture_is_bilinear_in_level_0(renderer, tmp_path, filt):
    img = _image(2, (12, 10))
    mat = clshade.Material(ambient=(1, 1, 1), diffuse=(0, 0, 0), specular=(0, 0, 0),
                           texture=str(_png(tmp_path, img)))
    got = renderer.render_float(_flat_scene(mat, filt))
    u, v, inside = _snapped_uv()
    want = ref.texel_bilinear(ref.srgb_decode(img / 255.0), u, v)
    np.testing.assert_allclose(got[inside], want[inside], atol=2e-5)
    assert np.all(got[~inside] == 0.0)


def test_mip_levels_are_area_averages():
    rng = np.random.default_rng(3)
    a = rng.random((8, 12, 4)).astype(np.float32)
    levels = mip_levels(a)
    assert [x.shape[:2] for x in levels] == [(8, 12), (4, 6), (2, 3), (1, 1)]
    np.testing.assert_allclose(levels[1], a.reshape(4, 2, 6, 2, 4).mean((1, 3)), atol=1e-6)
    np.testing.assert_allclose(levels[-1][0, 0], a.mean((0, 1)), atol=1e-5)
    tex = texture_from_image(Image.fromarray((a[..., :3] * 255).astype(np.uint8)))
    np.testing.assert_allclose(tex.levels[0][..., :3],
                               ref.srgb_decode((a[..., :3] * 255).astype(np.uint8) / 255.0),
                               atol=1e-6)


def _grazing_scene(path, filt, w=128, h=72):
    mat = clshade.Material(ambient=(1, 1, 1), diffuse=(0, 0, 0), specular=(0, 0, 0),
                           texture=str(path), uv_scale=(24.0, 24.0))
    return clshade.Scene(
        render=clshade.RenderSettings(width=w, height=h, texture_filter=filt),
        camera=clshade.Camera(position=(0.0, 0.6, 6.0), target=(0.0, 0.0, -4.0), fov=50.0),
        ambient=(1.0, 1.0, 1.0), lights=[],
        objects=[clshade.Object(mesh=clshade.plane(24.0), material=mat)])


def grazing_reference(pixels, scene, sub=12):
    cam, st = scene.camera, scene.render
    return ref.textured_ground_truth(pixels, cam.position, cam.target, cam.up, cam.fov,
                                     st.width, st.height, 24.0,
                                     scene.objects[0].material.uv_scale, sub)


def test_filtering_a_plane_at_a_grazing_angle_approaches_the_supersampled_truth(
        renderer, tmp_path):
    a = ((np.indices((32, 32)) // 4).sum(0) % 2).astype(np.uint8) * 255  # 4-texel checks
    pixels = np.stack([a, a, a], -1)
    path = _png(tmp_path, pixels)
    ref, full = grazing_reference(pixels, _grazing_scene(path, "nearest"))
    err = {}
    for filt in ("nearest", "bilinear", "trilinear", "anisotropic:16"):
        got = renderer.render_float(_grazing_scene(path, filt))
        err[filt] = float(np.sqrt(np.mean((got[full] - ref[full]) ** 2)))
    # mip levels stop the aliasing of level 0; anisotropy stops trilinear's blur
    assert err["trilinear"] < 0.6 * err["nearest"], err
    assert err["anisotropic:16"] < 0.8 * err["trilinear"], err
    assert err["anisotropic:16"] < 0.08, err


def test_a_base_colour_map_modulates_ambient_and_diffuse(renderer, tmp_path):
    img = _image(4, (8, 8))
    path = _png(tmp_path, img)
    light = clshade.Light(type="directional", direction=(0.0, -1.0, 0.0),
                          diffuse=(0.7, 0.7, 0.7), specular=(0, 0, 0), ambient=(0, 0, 0))
    kd, ka = np.array([0.9, 0.6, 0.3]), np.array([0.2, 0.3, 0.4])
    mat = clshade.Material(ambient=tuple(ka), diffuse=tuple(kd), specular=(0, 0, 0),
                           texture=str(path))
    scene = _flat_scene(mat, "nearest")
    scene = clshade.Scene(render=scene.render, camera=scene.camera, ambient=(0.5, 0.5, 0.5),
                          lights=[light], objects=scene.objects)
    got = renderer.render_float(scene)
    u, v, inside = _pixel_uv()
    texel = ref.texel_nearest(ref.srgb_decode(img / 255.0), u, v)
    want = np.clip(texel * (0.5 * ka + 0.7 * kd), 0, 1)
    h, w = img.shape[:2]
    edge = np.minimum(np.abs(u * w - np.round(u * w)), np.abs((1 - v) * h - np.round((1 - v) * h)))
    keep = inside & (edge > 1e-3)
    np.testing.assert_allclose(got[keep], want[keep], atol=2e-6)


def test_specular_and_emission_maps_multiply_their_colours(renderer, tmp_path):
    spec_img, emit_img = _image(5, (8, 8)), _image(6, (8, 8))
    mat = clshade.Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0.5, 0.5, 0.5),
                           emission=(0.3, 0.6, 0.9), shininess=1.0,
                           specular_texture=str(_png(tmp_path, spec_img, "s.png")),
                           emission_texture=str(_png(tmp_path, emit_img, "e.png")))
    # a light behind the eye, straight down: the Phong highlight is 1 everywhere on the plane
    # to within (R.V)^1 -- the test reads it back from the untextured render
    light = clshade.Light(type="directional", direction=(0.0, -1.0, 0.0), diffuse=(0, 0, 0),
                          specular=(1, 1, 1), ambient=(0, 0, 0))
    base = _flat_scene(mat, "nearest")
    scene = clshade.Scene(render=base.render, camera=base.camera, ambient=(0, 0, 0),
                          lights=[light], objects=base.objects)
    plain = clshade.Scene(render=base.render, camera=base.camera, ambient=(0, 0, 0),
                          lights=[light], objects=[clshade.Object(
                              mesh=clshade.plane(2.0),
                              material=clshade.Material(ambient=(0, 0, 0), diffuse=(0, 0, 0),
                                                        specular=(0.5, 0.5, 0.5),
                                                        shininess=1.0))])
    got = renderer.render_float(scene)
    highlight = renderer.render_float(plain) / 0.5  # (R.V)^s for a white specular
    u, v, inside = _pixel_uv()
    spec = ref.texel_nearest(spec_img / 255.0, u, v)  # a data map: no sRGB decoding
    emit = ref.texel_nearest(ref.srgb_decode(emit_img / 255.0), u, v)
    want = np.clip(np.array([0.3, 0.6, 0.9]) * emit + 0.5 * spec * highlight, 0, 1)
    edge = np.minimum(np.abs(u * 8 - np.round(u * 8)), np.abs((1 - v) * 8 - np.round((1 - v) * 8)))
    keep = inside & (edge > 1e-3)
    np.testing.assert_allclose(got[keep], want[keep], atol=1e-5)


def test_gouraud_colours_are_modulated_by_the_texture(renderer, tmp_path):
    img = _image(7, (8, 8))
    mat = clshade.Material(ambient=(1, 1, 1), diffuse=(0, 0, 0), specular=(0, 0, 0),
                           texture=str(_png(tmp_path, img)))
    got = renderer.render_float(_flat_scene(mat, "nearest", shading="gouraud"))
    u, v, inside = _pixel_uv()
    want = ref.texel_nearest(ref.srgb_decode(img / 255.0), u, v)
    edge = np.minimum(np.abs(u * 8 - np.round(u * 8)), np.abs((1 - v) * 8 - np.round((1 - v) * 8)))
    keep = inside & (edge > 1e-3)
    np.testing.assert_allclose(got[keep], want[keep], atol=1e-6)


def test_primitives_have_texture_coordinates_in_the_unit_square():
    for name in ("sphere", "plane", "cube", "torus", "cylinder"):
        m = clshade.primitive(name)
        assert m.uvs is not None and m.uvs.shape == (len(m.positions), 2), name
        assert m.uvs.min() >= 0.0 and m.uvs.max() <= 1.0, name
    p = clshade.plane(2.0)  # u along +x, v along -z
    np.testing.assert_allclose(p.uvs, np.stack([p.positions[:, 0] / 2 + 0.5,
                                                0.5 - p.positions[:, 2] / 2], -1))


def _textured_quad_scene(renderer, mesh_or_file, material=None):
    kw = {} if material is None else {"material": material}
    return clshade.Scene(
        render=clshade.RenderSettings(width=64, height=48, texture_filter="nearest"),
        camera=clshade.Camera(position=(0.0, 0.0, 3.0)), ambient=(1, 1, 1), lights=[],
        objects=[clshade.Object(mesh=mesh_or_file, **kw)])


def _quad(trimesh):
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    return v, f, uv


def test_a_gltf_base_colour_texture_renders_as_the_same_texture_named_in_toml(
        renderer, tmp_path):
    import trimesh

    img = _image(8, (8, 8))
    v, f, uv = _quad(trimesh)
    m = trimesh.Trimesh(v, f, process=False)
    m.visual = trimesh.visual.TextureVisuals(uv=uv, material=trimesh.visual.material.PBRMaterial(
        baseColorTexture=Image.fromarray(img), metallicFactor=0.0, roughnessFactor=1.0,
        name="checks"))
    m.export(tmp_path / "quad.glb")
    (mesh, fields), = clshade.scene.files.load_mesh_groups(tmp_path / "quad.glb")
    assert isinstance(fields["texture"], clshade.Texture)
    from_file = renderer.render(_textured_quad_scene(
        renderer, mesh, clshade.Material(**{**fields, "ambient": (1, 1, 1)})))
    by_hand = renderer.render(_textured_quad_scene(
        renderer, clshade.Mesh(v, np.tile([0, 0, 1.0], (4, 1)), f, "q", uvs=uv),
        clshade.Material(**{**fields, "ambient": (1, 1, 1),
                            "texture": str(_png(tmp_path, img))})))
    assert np.array_equal(from_file, by_hand)
    assert from_file.std() > 20  # a texture, not a flat colour


def test_an_obj_mtl_map_kd_renders_as_the_same_texture_named_in_toml(renderer, tmp_path):
    img = _image(9, (4, 4))
    _png(tmp_path, img, "checks.png")
    (tmp_path / "q.mtl").write_text("newmtl m\nKa 1 1 1\nKd 0 0 0\nKs 0 0 0\n"
                                    "map_Kd checks.png\n")
    (tmp_path / "q.obj").write_text(
        "mtllib q.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl m\n"
        "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n")
    head = """
[render]
width = 64
height = 48
texture_filter = "nearest"
[camera]
position = [0, 0, 3]
[ambient]
color = [1, 1, 1]
"""
    (tmp_path / "file.toml").write_text(head + '[[objects]]\nmesh = "q.obj"\n')
    (tmp_path / "hand.toml").write_text(
        head + '[[objects]]\nmesh = {type = "plane", size = 2}\nrotate = [90, 0, 0]\n'
        'material = {ambient = [1, 1, 1], diffuse = [0, 0, 0], specular = [0, 0, 0], '
        'texture = "checks.png"}\n')
    a = renderer.render(clshade.load_scene(tmp_path / "file.toml"))
    b = renderer.render(clshade.load_scene(tmp_path / "hand.toml"))
    covered = a.sum(-1) > 0
    assert covered.mean() > 0.3 and a[covered].std() > 20
    assert np.array_equal(a, b)


# ---------------------------------------------------------------------------- bad input

BASE = GOOD.split("[[objects]]")[0]  # the bad-input tests' scene, without its object


def _stl(tmp_path):
    import trimesh

    trimesh.creation.box().export(tmp_path / "box.stl")


def _bad_mtl(tmp_path):
    (tmp_path / "q.mtl").write_text("newmtl m\nKd 1 1 1\nmap_Kd missing.png\n")
    (tmp_path / "q.obj").write_text("mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
                                    "vt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n")


BAD = [
    ("missing texture", '[[objects]]\nmesh = "plane"\nmaterial = {texture = "nope.png"}\n',
     None, ["objects[0].material.texture", "no such texture file", "nope.png"]),
    ("corrupt png", '[[objects]]\nmesh = "plane"\nmaterial = {texture = "bad.png"}\n',
     lambda p: (p / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00garbage" * 9),
     ["objects[0].material.texture", "bad.png", "cannot read it as an image"]),
    ("texture without uvs", '[[objects]]\nmesh = "box.stl"\nmaterial = {texture = "t.png"}\n',
     lambda p: (_stl(p), Image.new("RGB", (4, 4)).save(p / "t.png")),
     ["objects[0].material.texture", "box.stl", "no UVs"]),
    ("uvs without a texture", '[[objects]]\nmesh = "plane"\nmaterial = {uv_scale = [2, 2]}\n',
     None, ["objects[0].material.uv_scale", "textured material"]),
    ("alpha mask without a texture",
     '[[objects]]\nmesh = "plane"\nmaterial = {alpha_cutoff = 0.5, emission_texture = "t.png"}\n',
     lambda p: Image.new("RGB", (4, 4)).save(p / "t.png"),
     ["objects[0].material.alpha_cutoff", "base-colour texture"]),
    ("bad wrap", '[[objects]]\nmesh = "plane"\nmaterial = {texture = "t.png", '
     'texture_wrap = "tile"}\n', lambda p: Image.new("RGB", (4, 4)).save(p / "t.png"),
     ["objects[0].material.texture_wrap", "tile"]),
    ("bad filter", '[[objects]]\nmesh = "plane"\n', None, ["render.texture_filter", "fuzzy"]),
    ("missing map_Kd", '[[objects]]\nmesh = "q.obj"\n', _bad_mtl,
     ["objects[0].mesh", "q.mtl", "map_Kd", "missing.png"]),
]


@pytest.mark.parametrize("name,objects,make,words", BAD, ids=[c[0] for c in BAD])
def test_bad_texture_input_is_one_line_and_writes_nothing(tmp_path, capsys, name, objects,
                                                          make, words):
    from clshade.apps.cli import main

    if make is not None:
        make(tmp_path)
    text = BASE + objects
    if name == "bad filter":
        text = text.replace("height = 24", 'height = 24\ntexture_filter = "fuzzy"')
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out.png"
    out.write_bytes(b"old")
    code = main(["render", str(scene), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert out.read_bytes() == b"old"


def test_what_a_gltf_holds_that_is_not_used_is_one_warning_line(tmp_path, capsys):
    import json

    import trimesh

    from clshade.apps.cli import main

    trimesh.creation.box().export(tmp_path / "box.gltf")
    g = json.loads((tmp_path / "box.gltf").read_text())
    g["animations"] = [{"channels": [], "samplers": []}]
    g["cameras"] = [{"type": "perspective", "perspective": {"yfov": 1, "znear": 0.1}}]
    g["materials"] = [{"normalTexture": {"index": 0}}]
    (tmp_path / "box.gltf").write_text(json.dumps(g))
    (tmp_path / "scene.toml").write_text(BASE + '[[objects]]\nmesh = "box.gltf"\n')
    code = main(["render", str(tmp_path / "scene.toml"), "-o", str(tmp_path / "o.png"),
                 "--explain"])
    cap = capsys.readouterr()
    assert code == 0, cap.err
    warn = [ln for ln in cap.err.splitlines() if "warning" in ln]
    assert len(warn) == 1, cap.err
    for w in ("box.gltf", "1 animation", "1 camera", "normal maps"):
        assert w in warn[0], warn
    assert "not used: box.gltf" in cap.out  # and in --explain
    plain = tmp_path / "plain.toml"
    plain.write_text(BASE + '[[objects]]\nmesh = "sphere"\n')
    assert main(["render", str(plain), "-o", str(tmp_path / "p.png")]) == 0
    assert "warning" not in capsys.readouterr().err


def _mask_scene(tmp_path, half: bool):
    """A quad over a ground plane, lit straight down: either the whole quad with a texture
    whose alpha is 0 on its left half (an alpha mask), or the right half of the quad as
    geometry, untextured."""
    rgba = np.array([[[255, 255, 255, 0], [255, 255, 255, 255]]], np.uint8)
    path = tmp_path / "half.png"
    Image.fromarray(rgba, "RGBA").save(path)
    if half:
        quad = clshade.Object(mesh=clshade.plane((1.0, 2.0)), translate=(0.5, 1.0, 0.0))
    else:
        quad = clshade.Object(mesh=clshade.plane(2.0), translate=(0.0, 1.0, 0.0),
                              material=clshade.Material(texture=str(path), alpha_cutoff=0.5,
                                                        texture_wrap="clamp"))
    return clshade.Scene(
        render=clshade.RenderSettings(width=120, height=90, shadow_filter="hard",
                                      shadow_map_size=256, texture_filter="nearest"),
        camera=clshade.Camera(position=(0.0, 3.0, 4.0), target=(0.0, 0.3, 0.0)),
        lights=[clshade.Light(type="directional", direction=(0.0, -1.0, -0.2), shadows=True)],
        objects=[quad, clshade.Object(mesh=clshade.plane(6.0))])


def test_an_alpha_mask_cuts_the_surface_out_in_the_view_and_in_shadows(renderer, tmp_path):
    masked = renderer.render_frame(_mask_scene(tmp_path, False), want_gbuffer=True)
    geometric = renderer.render_frame(_mask_scene(tmp_path, True), want_gbuffer=True)
    a, b = masked.image.astype(int), geometric.image.astype(int)
    differ = np.abs(a - b).max(-1) > 2
    # the cut is at u = 0.5 where the alpha crosses the cutoff, the half quad's edge there:
    # only pixels along that edge (and its shadow's) may differ
    assert differ.mean() < 0.01, differ.mean()
    quad = masked.gbuffer.object == 0
    assert quad.mean() > 0.05 and (quad != (geometric.gbuffer.object == 0)).mean() < 0.005
    # and the shadow: the ground under the cut-out half is lit
    sm_masked = renderer.shadow_maps(_mask_scene(tmp_path, False))[0].depth
    sm_half = renderer.shadow_maps(_mask_scene(tmp_path, True))[0].depth
    assert (np.abs(sm_masked - sm_half) > 1e-6).mean() < 0.01
    solid = _mask_scene(tmp_path, True)
    whole = clshade.Scene(render=solid.render, camera=solid.camera, lights=solid.lights,
                          objects=[clshade.Object(mesh=clshade.plane(2.0),
                                                  translate=(0.0, 1.0, 0.0)),
                                   solid.objects[1]])
    assert (np.abs(renderer.shadow_maps(whole)[0].depth - sm_half) > 1e-6).mean() > 0.02
