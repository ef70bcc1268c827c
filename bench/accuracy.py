"""Independent references for the accuracy-versus-time benchmarks, and their error metrics.

Nothing here uses clshade's kernels for a reference:

- shadows: a sphere over a ground plane under a spot light.  Point-light visibility is a ray
  from each ground point to the light, tested against the analytic sphere; area-light
  visibility is the fraction of ``AREA_SAMPLES`` points on the light's disk (diameter
  ``light_size``, facing along the spot's axis) that such rays reach.
- motion blur: the mean of many whole sub-frames (``REFERENCE_SUBFRAMES``), the exposure's
  ground truth.
- lighting: the lighting equation evaluated in numpy at the analytic sphere's surface.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import sys
from pathlib import Path

import numpy as np

import clshade

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
import reference as ref  # noqa: E402  (the tests' numpy references)

QUICK = os.environ.get("CLSHADE_BENCH_QUICK") == "1"
AREA_SAMPLES = 256
REFERENCE_SUBFRAMES = 128 if not QUICK else 32

# ------------------------------------------------------------------ shadows

SPHERE_C, SPHERE_R = np.array([0.0, 1.0, 0.0]), 0.8
SPOT_POS, SPOT_DIR = np.array([1.2, 4.5, 0.6]), np.array([-0.25, -1.0, -0.1])
LIGHT_SIZE = 0.6
EYE, TARGET = (0.0, 5.0, 5.5), (-0.5, 0.0, -0.5)
GREY = clshade.Material(ambient=(0, 0, 0), diffuse=(0.8, 0.8, 0.8), specular=(0, 0, 0))


def shadow_scene(size=(320, 240)) -> clshade.Scene:
    return clshade.Scene(
        render=clshade.RenderSettings(width=size[0], height=size[1], shading="shadow"),
        camera=clshade.Camera(position=EYE, target=TARGET, fov=45),
        lights=[clshade.Light(type="spot", position=tuple(SPOT_POS), direction=tuple(SPOT_DIR),
                              inner_cone=50.0, outer_cone=55.0, shadows=True,
                              light_size=LIGHT_SIZE)],
        objects=[clshade.Object(mesh=clshade.plane(14.0), material=GREY),
                 clshade.Object(mesh=clshade.sphere(SPHERE_R, 128, 64),
                                translate=tuple(SPHERE_C), material=GREY)])


def _blocked(P, S):
    """Does the segment P -> S (broadcast, (..., 3)) pass through the analytic sphere?"""
    d = S - P
    length = np.linalg.norm(d, axis=-1)
    d = d / length[..., None]
    oc = P - SPHERE_C
    b = (oc * d).sum(-1)
    c = (oc * oc).sum(-1) - SPHERE_R ** 2
    disc = b * b - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    return (disc > 0) & (t > 1e-4) & (t < length)


@functools.lru_cache(maxsize=4)
def shadow_truth(size=(320, 240)):
    """(ground mask, point-light visibility, area-light visibility) per pixel, from rays cast
    from the ground point each camera ray hits (the analytic plane y = 0)."""
    w, h = size
    dirs = ref.camera_rays(EYE, TARGET, (0, 1, 0), 45, w, h)
    t_sph, _ = ref.hit_sphere(EYE, dirs, SPHERE_C, SPHERE_R * 1.01)
    t = ref.hit_plane_y(np.asarray(EYE, float), dirs, 0.0)
    P = np.asarray(EYE) + dirs * np.where(np.isfinite(t), t, 0.0)[..., None]
    axis = SPOT_DIR / np.linalg.norm(SPOT_DIR)
    to = P - SPOT_POS
    cos_a = (to * axis).sum(-1) / np.linalg.norm(to, axis=-1)
    ground = (np.isfinite(t) & ~np.isfinite(t_sph) & (np.abs(P[..., [0, 2]]) < 6.5).all(-1)
              & (cos_a > np.cos(np.radians(48.0))))
    Pg = P[ground]
    point = ~_blocked(Pg, SPOT_POS[None])
    # the light's disk: Vogel spiral of AREA_SAMPLES points, perpendicular to the axis
    u = np.cross(axis, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    k = np.arange(AREA_SAMPLES)
    r = LIGHT_SIZE / 2 * np.sqrt((k + 0.5) / AREA_SAMPLES)
    a = k * np.pi * (3 - np.sqrt(5))
    S = SPOT_POS + (r * np.cos(a))[:, None] * u + (r * np.sin(a))[:, None] * v
    area = np.zeros(len(Pg))
    for s in S:
        area += ~_blocked(Pg, s[None])
    area /= AREA_SAMPLES
    pv = np.zeros((h, w))
    av = np.zeros((h, w))
    pv[ground], av[ground] = point, area
    return ground, pv, av


def shadow_errors(vis: np.ndarray, size=(320, 240)) -> dict:
    """Over the ground pixels in or near the shadow (where either reference is not fully
    lit, grown by 3 pixels): the fraction whose lit/shadowed call (visibility > 0.5) differs
    from the point light's rays, and the mean absolute error against the area light."""
    ground, pv, av = shadow_truth(size)
    region = ref.grow((pv < 0.5) | (av < 0.999), 3) & ground
    v = vis[..., 0] if vis.ndim == 3 else vis
    return {"mismatch_point": float(((v > 0.5) != (pv > 0.5))[region].mean()),
            "mae_area": float(np.abs(v - av)[region].mean())}



# ------------------------------------------------------------------ motion blur

MOTION = ROOT / "scenes" / "motion.toml"


def motion_scene(size=(320, 180)) -> clshade.Scene:
    """scenes/motion.toml with shadows off (the image-space methods do not move shadows;
    the comparison is about the blur)."""
    s = clshade.load_scene(MOTION)
    s = dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=False) for lt in s.lights])
    return dataclasses.replace(s, render=dataclasses.replace(s.render, width=size[0],
                                                             height=size[1]))


@functools.lru_cache(maxsize=4)
def motion_truth(renderer_id: int, size=(320, 180)) -> np.ndarray:
    r = _RENDERERS[renderer_id]
    return r.render_float(motion_scene(size), motion_blur=REFERENCE_SUBFRAMES,
                          motion_blur_method="reference")


_RENDERERS: dict[int, clshade.Renderer] = {}


def motion_errors(renderer: clshade.Renderer, img: np.ndarray, size=(320, 180)) -> dict:
    _RENDERERS[id(renderer)] = renderer
    truth = motion_truth(id(renderer), size)
    mse = float(np.mean((img.astype(np.float64) - truth) ** 2))
    return {"psnr_db": float(10 * np.log10(1.0 / max(mse, 1e-12)))}


# ------------------------------------------------------------------ lighting

LIT_EYE = (0.0, 0.6, 4.0)
LIT_MAT = dict(ambient=(0.1, 0.1, 0.1), diffuse=(0.7, 0.4, 0.3), specular=(0.9, 0.9, 0.9),
               emission=(0.0, 0.0, 0.0), shininess=40.0)
LIT_LIGHTS = [dict(type="point", position=(2.0, 3.0, 3.0), diffuse=(1, 1, 1),
                   specular=(1, 1, 1), ambient=(0, 0, 0), attenuation=(1.0, 0.02, 0.01)),
              dict(type="directional", direction=(-0.5, -0.3, -1.0), diffuse=(0.3, 0.3, 0.4),
                   specular=(0.5, 0.5, 0.5), ambient=(0, 0, 0))]


def lighting_scene(segments: int, size=(256, 192)) -> clshade.Scene:
    return clshade.Scene(
        render=clshade.RenderSettings(width=size[0], height=size[1]),
        camera=clshade.Camera(position=LIT_EYE, target=(0, 0, 0), fov=40),
        ambient=(0.1, 0.1, 0.1), lights=[clshade.Light(**lt) for lt in LIT_LIGHTS],
        objects=[clshade.Object(mesh=clshade.sphere(1.0, segments, max(2, segments // 2)),
                                material=clshade.Material(**LIT_MAT))])


@functools.lru_cache(maxsize=4)
def lighting_truth(size=(256, 192)):
    w, h = size
    dirs = ref.camera_rays(LIT_EYE, (0, 0, 0), (0, 1, 0), 40, w, h)
    t, closest = ref.hit_sphere(LIT_EYE, dirs, np.zeros(3), 1.0)
    P = np.asarray(LIT_EYE) + dirs * np.where(np.isfinite(t), t, 0.0)[..., None]
    N = P / np.maximum(np.linalg.norm(P, axis=-1, keepdims=True), 1e-12)
    img = ref.phong(P, N, LIT_EYE, LIT_MAT, LIT_LIGHTS, (0.1, 0.1, 0.1))
    return img, np.isfinite(t) & (closest < 0.97)


def lighting_errors(img: np.ndarray, size=(256, 192)) -> dict:
    truth, inside = lighting_truth(size)
    err = np.abs(img.astype(np.float64) - truth)[inside] * 255.0
    return {"mean_8bit": float(err.mean()), "max_8bit": float(err.max())}


# ------------------------------------------------------------------ textures

TEX_EYE, TEX_TARGET, TEX_FOV = (0.0, 0.6, 6.0), (0.0, 0.0, -4.0), 50.0
TEX_PLANE, TEX_REPEAT = 24.0, (24.0, 24.0)


def checker_pixels(n: int = 64, check: int = 4) -> np.ndarray:
    """An n x n RGB image of check x check-texel squares, black and white."""
    a = ((np.indices((n, n)) // check).sum(0) % 2).astype(np.uint8) * 255
    return np.stack([a, a, a], -1)


def texture_scene(path, size=(256, 144)) -> clshade.Scene:
    """A checkered plane seen at a grazing angle, its texel under unlit white ambient: the
    colour is the filtered texture alone."""
    mat = clshade.Material(ambient=(1, 1, 1), diffuse=(0, 0, 0), specular=(0, 0, 0),
                           texture=str(path), uv_scale=TEX_REPEAT)
    return clshade.Scene(
        render=clshade.RenderSettings(width=size[0], height=size[1]),
        camera=clshade.Camera(position=TEX_EYE, target=TEX_TARGET, fov=TEX_FOV),
        ambient=(1.0, 1.0, 1.0), lights=[],
        objects=[clshade.Object(mesh=clshade.plane(TEX_PLANE), material=mat)])


@functools.lru_cache(maxsize=4)
def texture_truth(size=(256, 144)):
    return ref.textured_ground_truth(checker_pixels(), TEX_EYE, TEX_TARGET, (0, 1, 0),
                                     TEX_FOV, size[0], size[1], TEX_PLANE, TEX_REPEAT,
                                     sub=8 if QUICK else 16)


def texture_errors(img: np.ndarray, size=(256, 144)) -> dict:
    """RMS error (linear values) against the texture integrated over each pixel, over the
    pixels wholly on the plane."""
    truth, inside = texture_truth(size)
    d = img.astype(np.float64)[inside] - truth[inside]
    return {"rmse": float(np.sqrt(np.mean(d ** 2)))}
