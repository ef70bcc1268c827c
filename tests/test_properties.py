"""Property tests (hypothesis): the rasteriser against the numpy reference of its fixed-point
rules for any triangles, closed meshes watertight at any resolution and pose, a scene and its
camera moved together rendering the same, and the lighting kernel against the numpy equation
for any light and material."""

import numpy as np
import reference as ref
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import clshade

W, H = 64, 32  # dyadic: vertices given in 1/256 pixel snap exactly (see test_raster)
PROPS = settings(max_examples=30, deadline=None, derandomize=True,
                 suppress_health_check=[HealthCheck.function_scoped_fixture,
                                        HealthCheck.too_slow])


def clip_from_subpixel(sx, sy, z):
    x = 2.0 * np.asarray(sx, float) / (W * 256) - 1.0
    y = 1.0 - 2.0 * np.asarray(sy, float) / (H * 256)
    z = np.broadcast_to(z, x.shape)
    return np.stack([x, y, z, np.ones_like(x)], 1).astype(np.float32)


# a vertex coordinate in 1/256 pixel: anywhere (off screen too), on a pixel centre, on a tile
# border (multiples of 8 pixels), or on a pixel edge
def coordinate(limit):
    anywhere = st.integers(-3000, limit + 3000)
    return st.one_of(anywhere, anywhere.map(lambda v: v // 256 * 256 + 128),
                     st.integers(-1, limit // 2048 + 1).map(lambda t: t * 2048),
                     anywhere.map(lambda v: v // 256 * 256))


vertex = st.tuples(coordinate(W * 256), coordinate(H * 256))


@st.composite
def triangle_sets(draw):
    n = draw(st.integers(1, 12))
    tris = []
    for _ in range(n):
        a, b = draw(vertex), draw(vertex)
        if draw(st.booleans()):  # a sliver: the third vertex near the line a-b
            t = draw(st.floats(0.0, 1.0))
            c = (int(a[0] + t * (b[0] - a[0])) + draw(st.integers(-3, 3)),
                 int(a[1] + t * (b[1] - a[1])) + draw(st.integers(-3, 3)))
        else:
            c = draw(vertex)
        tris.append((a, b, c))
    return tris


@PROPS
@given(triangle_sets())
def test_any_triangles_match_the_reference(renderer, tris):
    n = len(tris)
    depth = (np.arange(n) + 1) / (n + 1)  # distinct: the later triangle is nearer
    sx = np.array([[v[0] for v in t] for t in tris])
    sy = np.array([[v[1] for v in t] for t in tris])
    clip = np.concatenate([clip_from_subpixel(sx[i], sy[i], depth[i]) for i in range(n)])
    s = ref.snap(clip, W, H)
    owner = np.full((H, W), -1)
    for i in range(n):  # nearer triangles later: each overwrites what it covers
        owner[ref.coverage(s[3 * i:3 * i + 3], W, H)] = i
    ids, d = renderer.rasterize(clip, np.arange(3 * n).reshape(n, 3), W, H)
    assert np.array_equal(ids, owner), f"{(ids != owner).sum()} pixels differ"
    assert np.isfinite(d).all()


MESHES = {"sphere": clshade.sphere(1.0, 29, 15), "torus": clshade.torus(0.8, 0.3, 31, 17),
          "cube": clshade.cube(1.2), "cylinder": clshade.cylinder(0.6, 1.4, 23)}


@PROPS
@given(st.sampled_from(sorted(MESHES)), st.tuples(*[st.floats(-180, 180)] * 3),
       st.integers(8, 160), st.integers(8, 120), st.floats(1.6, 6.0))
def test_closed_meshes_are_watertight_at_any_resolution(renderer, name, rotate, w, h, dist):
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=w, height=h),
        camera=clshade.Camera(position=(0.2, 0.5, dist), target=(0, 0, 0), fov=50),
        objects=[clshade.Object(mesh=MESHES[name], rotate=rotate)])
    front = renderer.gbuffer(scene, cull="back").object >= 0
    back = renderer.gbuffer(scene, cull="front").object >= 0
    assert np.array_equal(front, back), f"{(front != back).sum()} pixels crack"


SCENE_MAT = clshade.Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.7, 0.5, 0.3),
                             specular=(0.6, 0.6, 0.6), shininess=24.0)


def small_scene(offset):
    o = np.asarray(offset, float)
    return clshade.Scene(
        render=clshade.RenderSettings(width=96, height=64),
        camera=clshade.Camera(position=tuple(o + (0.5, 2.0, 4.0)), target=tuple(o + (0, 0.5, 0))),
        lights=[clshade.Light(type="point", position=tuple(o + (1.0, 3.0, 2.0)),
                              attenuation=(1.0, 0.05, 0.01)),
                clshade.Light(type="directional", direction=(0.3, -1.0, -0.5))],
        objects=[clshade.Object(mesh=clshade.sphere(0.7, 24, 12),
                                translate=tuple(o + (0, 0.7, 0)), material=SCENE_MAT),
                 clshade.Object(mesh=clshade.plane(6.0, 4), translate=tuple(o),
                                material=SCENE_MAT)])


@PROPS
@given(st.tuples(*[st.floats(-1e5, 1e5)] * 3))
def test_moving_scene_and_camera_together_changes_nothing(renderer, offset):
    """Eye-space coordinates are composed in float64 on the host, so a scene far from the
    origin renders as it does at the origin: the same pixels covered, colours within one
    8-bit step."""
    a = renderer.render_frame(small_scene((0, 0, 0)), want_gbuffer=True)
    b = renderer.render_frame(small_scene(offset), want_gbuffer=True)
    assert (a.gbuffer.object != b.gbuffer.object).mean() < 0.002
    same = a.gbuffer.object == b.gbuffer.object
    diff = np.abs(a.image.astype(int) - b.image)[same]
    assert diff.max() <= 1, diff.max()


colour = st.tuples(*[st.floats(0.0, 1.0)] * 3)


@st.composite
def lights(draw):
    kind = draw(st.sampled_from(["directional", "point", "spot"]))
    pos = draw(st.tuples(st.floats(-3, 3), st.floats(1.5, 4), st.floats(-1, 3)))
    inner = draw(st.floats(5.0, 40.0))
    return dict(type=kind, position=pos,
                direction=draw(st.tuples(st.floats(-0.5, 0.5), st.just(-1.0),
                                         st.floats(-0.5, 0.5))),
                ambient=draw(colour), diffuse=draw(colour), specular=draw(colour),
                attenuation=(1.0, draw(st.floats(0.0, 0.3)), draw(st.floats(0.0, 0.1))),
                inner_cone=inner, outer_cone=inner + draw(st.floats(0.0, 30.0)))


@PROPS
@given(lights(), colour, colour, st.floats(1.0, 200.0))
# found on a GPU machine's hypothesis: a broad highlight cut at the terminator
@example(dict(type="point", position=(0.0, 1.5, 0.0), direction=(0.0, -1.0, 0.0),
              ambient=(0.0, 0.0, 0.0), diffuse=(0.0, 0.0, 0.0), specular=(1.0, 0.0, 0.0),
              attenuation=(1.0, 0.0, 0.0), inner_cone=5.0, outer_cone=5.0),
         (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 1.0)
def test_lighting_matches_the_equation_for_any_light(renderer, light, diffuse, specular,
                                                     shininess):
    eye, centre, radius = (0.0, 0.5, 4.0), (0.0, 0.0, 0.0), 1.0
    w, h = 96, 72
    mat = dict(ambient=(0.1, 0.1, 0.1), diffuse=diffuse, specular=specular,
               emission=(0.0, 0.0, 0.0), shininess=shininess)
    scene = clshade.Scene(
        render=clshade.RenderSettings(width=w, height=h),
        camera=clshade.Camera(position=eye, target=centre, fov=40),
        ambient=(0.1, 0.1, 0.1), lights=[clshade.Light(**light)],
        objects=[clshade.Object(mesh=clshade.sphere(radius, 192, 96),
                                material=clshade.Material(**mat))])
    got = renderer.render(scene).astype(float)
    dirs = ref.camera_rays(eye, centre, (0, 1, 0), 40, w, h)
    t, closest = ref.hit_sphere(np.asarray(eye), dirs, np.asarray(centre), radius)
    P = np.asarray(eye) + dirs * np.where(np.isfinite(t), t, 0)[..., None]
    N = (P - centre) / radius
    want = np.rint(ref.phong(P, N, eye, mat, [light], (0.1, 0.1, 0.1)) * 255)
    # away from the silhouette, where a tessellated sphere and the true one part, and from
    # where the equation jumps (the terminator, N.L = 0, past which the specular term drops
    # to zero however bright; a spot's hard cone edge): the tessellated surface's point and
    # normal are the true ones to ~1e-4, enough to move a jump across a pixel centre
    inner = np.isfinite(t) & (closest < 0.97 * radius)
    if light["type"] == "directional":
        L = -np.asarray(light["direction"]) / np.linalg.norm(light["direction"])
    else:
        L = np.asarray(light["position"]) - P
        L /= np.linalg.norm(L, axis=-1, keepdims=True)
    inner &= np.abs((N * L).sum(-1)) > 0.01
    if light["type"] == "spot" and light["outer_cone"] - light["inner_cone"] < 0.5:
        d = np.asarray(light["direction"]) / np.linalg.norm(light["direction"])
        cos_a = (-L * d).sum(-1)
        inner &= np.abs(cos_a - np.cos(np.radians(light["outer_cone"]))) > 0.005
    err = np.abs(got - want)[inner]
    assert err.max() <= 3, f"max error {err.max()}"


def test_the_property_strategies_draw_hard_cases():
    """The coordinate strategy reaches pixel centres, tile borders and off-screen vertices."""
    seen = {"centre": False, "tile": False, "off": False}

    @settings(max_examples=300, deadline=None, derandomize=True)
    @given(coordinate(W * 256))
    def look(v):
        seen["centre"] |= v % 256 == 128
        seen["tile"] |= v % 2048 == 0
        seen["off"] |= v < 0 or v > W * 256

    look()
    assert all(seen.values()), seen
