"""Shading a run of samples in scalar lanes (lighting_scalar.h, DeviceProfile.shade_lanes):
the same bytes and float values as a sample a work-item in vectors, where it applies; the
lighting equation in numpy through it; and the frames it leaves to the vector kernel."""

import dataclasses

import numpy as np
import pytest
from test_lighting import LIGHTS, MAT, compare, sphere_scene

import clshade
from clshade.gpu.profile import DeviceProfile

# a spot whose cone has no soft edge (inner == outer: a step)
STEP_SPOT = dict(LIGHTS["spot"], inner_cone=14.0, outer_cone=14.0)


@pytest.fixture
def gbuffer(renderer):
    """The renderer shading through the G-buffer (shade_pixels), lanes as the test asks."""
    before = renderer.profile

    def use(lanes):
        renderer.profile = dataclasses.replace(before, direct_shading=False, shade_lanes=lanes)
        return renderer

    yield use
    renderer.profile = before


def scene(lights, materials, shading="phong", size=(203, 61), supersample=2, ground=False,
          **render):
    """Objects with edges and background in every row, in a frame whose width is no
    multiple of 8 (runs cut short at the row's end); ``ground``: a floor under them, the
    third material, for their shadows."""
    def obj(mesh, at, m):  # a material's "receive_shadows" goes to its object
        m = dict(m)
        receive = m.pop("receive_shadows", True)
        return clshade.Object(mesh=mesh, translate=at, material=clshade.Material(**m),
                              receive_shadows=receive)

    objects = [obj(clshade.sphere(0.8, 48, 24), (-0.9, 0.0, 0.0), materials[0]),
               obj(clshade.cube(1.1), (0.9, 0.0, -0.3), materials[1])]
    if ground:
        objects.append(obj(clshade.plane(8.0), (0.0, -0.9, 0.0), materials[2]))
    return clshade.Scene(
        render=clshade.RenderSettings(width=size[0], height=size[1], shading=shading,
                                      supersample=supersample, **render),
        camera=clshade.Camera(position=(0.3, 0.4, 4.0), target=(0, 0, 0), fov=40.0),
        ambient=(0.15, 0.15, 0.2), lights=[clshade.Light(**lt) for lt in lights],
        objects=objects)


SHINY = dict(MAT, shininess=48.0)
CASES = {
    # every light kind, whole exponents (spec_pow's squarings alone)
    "kinds": ([LIGHTS["directional"], LIGHTS["point"], LIGHTS["spot"]], [MAT, SHINY], "phong"),
    # Blinn-Phong, an exponent with a fraction (exp2(s log2 x)), a step-edged spot, emission
    "blinn": ([STEP_SPOT, LIGHTS["point"]], [dict(MAT, shininess=12.5),
                                             dict(SHINY, emission=(0.2, 0.0, 0.1))], "blinn"),
    # no specular term anywhere (TERMS without it), no ambient light
    "diffuse": ([dict(LIGHTS["point"], specular=(0, 0, 0))],
                [dict(MAT, specular=(0, 0, 0), ambient=(0, 0, 0), emission=(0, 0, 0))] * 2,
                "phong"),
}


SHADOWED = [dict(LIGHTS["spot"], position=(0.5, 3.0, 3.0), direction=(-0.1, -0.7, -0.7),
                 shadows=True),
            dict(LIGHTS["directional"], direction=(-0.4, -1.0, -0.3), shadows=True),
            LIGHTS["point"]]
# shadowed lights, in lanes: the filters the lanes take (hard and PCF, a grid of a multiple
# of 4 taps a row, compared four at a time, and not), small maps so that footprints reach
# past a map's edge, a material that receives no shadow; a point light's cube (runs on one
# face of it in lanes, runs over two faces a sample at a time); the view of the shadows alone
SHADOW_CASES = {
    "pcf:4": (SHADOWED, [MAT, dict(SHINY, receive_shadows=False), MAT], "phong",
              dict(shadow_filter="pcf:4", shadow_map_size=96)),
    "pcf:3": (SHADOWED, [MAT, SHINY, MAT], "blinn", dict(shadow_filter="pcf:3",
                                                       shadow_map_size=128)),
    "hard": (SHADOWED, [SHINY, MAT, MAT], "phong", dict(shadow_filter="hard",
                                                      shadow_map_size=256)),
    "pcf:8 alone": (SHADOWED, [MAT, MAT, MAT], "shadow", dict(shadow_filter="pcf:8")),
    "cube": ([dict(LIGHTS["point"], position=(0.5, 2.5, 1.5), shadows=True),
              SHADOWED[0]], [MAT, SHINY, MAT], "phong", dict(shadow_filter="pcf:4")),
}


def lanes_and_vector(gbuffer, s):
    """The frame rendered a sample a work-item and in lanes: both frames, checked to have
    taken the kernel asked for."""
    frames = {}
    for lanes in (0, 8):
        r = gbuffer(lanes)
        frames[lanes] = r.render_frame(s)
        detail = next(p.detail for p in r.plan(s) if p.name == "shade")
        assert ("scalar, 8 samples a work-item" in detail) == (lanes == 8), detail
    return frames[0], frames[8]


@pytest.mark.parametrize("case", sorted(SHADOW_CASES))
def test_shadowed_lanes_give_the_bytes_and_values_of_a_sample_a_work_item(gbuffer, case):
    lights, mats, shading, render = SHADOW_CASES[case]
    a, b = lanes_and_vector(gbuffer, scene(lights, mats, shading, ground=True, **render))
    assert a.image.tobytes() == b.image.tobytes()
    assert a.linear.tobytes() == b.linear.tobytes()
    grey = a.linear[..., 0]
    lit = (a.image != a.image[0, 0]).any(-1)
    assert 0.3 < lit.mean() < 0.98  # the floor, the objects, background above them
    if shading == "shadow":  # shadowed, lit, and PCF's fractions between
        assert (grey[lit] < 0.4).any() and (grey[lit] > 0.6).any()
        assert len(np.unique(grey[lit])) > 8


@pytest.mark.parametrize("case, bands", [("kinds", 1), ("pcf:4", 1), ("pcf:4", 3),
                                         ("cube", 3)])
def test_shade_visible_in_lanes_gives_the_bytes_of_a_pixel_a_work_item(renderer, case, bands):
    """The fused kernel (one sample a pixel, visibility buffer to 8-bit image) in lanes:
    the same bytes, linear and sRGB, whole and in bands of rows (launches with an offset,
    each band's own end for the caches' prefetches)."""
    lights, mats, shading, render = SHADOW_CASES.get(case) or (*CASES[case], {})
    mats = [*mats, MAT][:3]  # the floor's
    before = renderer.profile
    images = {}
    try:
        for lanes in (0, 8):
            renderer.profile = dataclasses.replace(before, direct_shading=True,
                                                   shade_lanes=lanes, read_bands=bands,
                                                   read_band_pixels=1000)
            for srgb in (False, True):
                s = scene(lights, mats, shading, supersample=1, ground=True, srgb=srgb,
                          **render)
                # bands only into a page-locked array (the executor's banded_tail)
                out = renderer.host_array((s.render.height, s.render.width, 3))
                images[lanes, srgb] = np.array(renderer.render(s, out=out))
                detail = next(p.detail for p in renderer.plan(s) if p.name == "shade")
                assert "from the visibility buffer" in detail, detail
                assert ("scalar, 8 pixels a work-item" in detail) == (lanes == 8), detail
    finally:
        renderer.profile = before
    for srgb in (False, True):
        assert images[0, srgb].tobytes() == images[8, srgb].tobytes(), srgb
    assert images[0, False].tobytes() != images[0, True].tobytes()
    lit = (images[0, True] != images[0, True][0, 0]).any(-1)
    assert 0.3 < lit.mean() < 0.98


@pytest.mark.parametrize("case", sorted(CASES))
def test_lanes_give_the_bytes_and_values_of_a_sample_a_work_item(gbuffer, case):
    lights, mats, shading = CASES[case]
    a, b = lanes_and_vector(gbuffer, scene(lights, mats, shading))
    assert a.image.tobytes() == b.image.tobytes()
    assert a.linear.tobytes() == b.linear.tobytes()  # every float, to the bit
    lit = (a.image != a.image[0, 0]).any(-1)
    assert 0.1 < lit.mean() < 0.8  # objects, their edges and background in the frame


def test_lanes_follow_the_lighting_equation(gbuffer):
    """The scalar lanes against the equation in numpy on ray-cast surfaces (test_lighting's
    reference), through the G-buffer at a sample a pixel."""
    r = gbuffer(8)
    lights = [LIGHTS["directional"], LIGHTS["point"], LIGHTS["spot"]]
    assert "scalar" in next(p.detail for p in r.plan(sphere_scene(lights)) if p.name == "shade")
    err, got, want, inside = compare(r, lights)
    assert want[inside].max() > 150
    assert err.max() <= 3, f"max error {err.max()} steps"
    assert err.mean() < 0.6


def test_the_analytic_shadow_tests_go_through_the_lanes(gbuffer):
    """test_shadows.py's analytic shadows and exact PCF fractions (render_float at a sample
    a pixel) take shade_pixels, so on a device whose profile has lanes they check them."""
    from test_shadows import sphere_over_plane

    for filt in ("hard", "pcf16", "pcf:3"):
        s = sphere_over_plane(filt)
        detail = next(p.detail for p in gbuffer(8).plan(s, outputs=("linear",))
                      if p.name == "shade")
        assert "scalar, 8 samples a work-item" in detail, (filt, detail)


def tinted(s):
    """``s`` with vertex colours on its first object (VERTEX_TINT): a gradient, so that no
    two lanes of a run share a tint."""
    mesh = s.objects[0].mesh
    y = mesh.positions[:, 1:2]
    colors = np.concatenate([0.5 + 0.5 * np.tanh(y), 0.8 - 0.3 * np.tanh(y),
                             np.full_like(y, 0.6)], axis=1).astype(np.float32)
    return dataclasses.replace(s, objects=[dataclasses.replace(
        s.objects[0], mesh=dataclasses.replace(mesh, colors=colors)), *s.objects[1:]])


@pytest.mark.parametrize("case", ["kinds", "pcf:4"])
def test_tinted_lanes_give_the_bytes_of_a_sample_a_work_item(gbuffer, case):
    """Vertex colours tinting the materials (VERTEX_TINT), shadowed and not."""
    lights, mats, shading, render = SHADOW_CASES.get(case) or (*CASES[case], {})
    mats = [*mats, MAT][:3]
    a, b = lanes_and_vector(gbuffer, tinted(scene(lights, mats, shading, ground=True,
                                                  **render)))
    assert a.image.tobytes() == b.image.tobytes()
    assert a.linear.tobytes() == b.linear.tobytes()


def test_textured_lanes_give_the_bytes_of_a_sample_a_work_item(gbuffer):
    """The bundled textured scene (base-colour texels tint the materials)."""
    s = clshade.load_scene("textures")
    s = dataclasses.replace(s, render=dataclasses.replace(s.render, width=203, height=61))
    a, b = lanes_and_vector(gbuffer, s)
    assert a.image.tobytes() == b.image.tobytes()
    assert a.linear.tobytes() == b.linear.tobytes()
    assert len(np.unique(a.image.reshape(-1, 3), axis=0)) > 100  # texels, not flat colour


@pytest.mark.parametrize("why", ["disk", "bilinear", "pcss", "shader"])
def test_frames_the_lanes_do_not_cover_keep_the_vector_kernel(gbuffer, root, why):
    shadowed = why in ("disk", "bilinear", "pcss")
    s = scene([dict(LIGHTS["spot"], shadows=shadowed)], [MAT, MAT],
              shadow_filter={"disk": "disk:8", "bilinear": "bilinear:2"}.get(why, "pcss"))
    if why == "shader":
        s = dataclasses.replace(s, render=dataclasses.replace(
            s.render, pixel_shader=str(root / "scenes" / "shaders" / "toon.cl")))
    detail = next(p.detail for p in gbuffer(8).plan(s) if p.name == "shade")
    assert "scalar, 8 samples" not in detail
    # --explain says why: the kernel a sample a work-item, and what keeps the lanes out
    reason = {"shader": "a user pixel shader"}.get(why, f"the {why} shadow filter")
    assert f"a sample a work-item, not in the profile's 8 scalar lanes: {reason}" in detail, \
        detail
    assert "scalar lanes" not in next(p.detail for p in gbuffer(0).plan(s) if p.name == "shade")


@pytest.mark.parametrize("bad", [3, 32, True, -8, 8.0])
def test_profile_takes_only_its_lane_counts(bad):
    with pytest.raises(ValueError, match="shade_lanes"):
        DeviceProfile(shade_lanes=bad)
