"""Shadow mapping on the host side: filters, map sizes, and each light's shadow frusta.

Spot lights get one perspective map (a cube of six when the cone is wider than 60 degrees),
point lights a cube of six 90-degree faces, directional lights an orthographic map fitted to
what the camera sees and to what can cast shadows into it (Williams 1978; the thesis's
T = Bias * P_light * V_light, applied here to camera eye-space positions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import mathutil as mu
from . import validate as v
from .errors import SceneError

MAX_MAP = 8192
PCSS_MAX_RADIUS = 32.0  # texels: the largest blocker search and filter radius
FILTER_CODES = {"hard": 0, "pcf": 1, "bilinear": 2, "disk": 3, "pcss": 4}
_ALIASES = {"pcf4": "pcf:2", "pcf16": "pcf:4", "pcf64": "pcf:8", "bilinear": "bilinear:1",
            "disk": "disk:16", "pcss": "pcss:32"}
_TAP_RANGE = {"pcf": (1, 16), "bilinear": (1, 8), "disk": (4, 128), "pcss": (4, 128)}


@dataclass(frozen=True)
class ShadowFilter:
    """A parsed shadow filter: kind (hard, pcf, bilinear, disk, pcss) and its tap count
    (K of a K x K grid for pcf and bilinear, N disk taps for disk and pcss)."""

    kind: str
    taps: int

    @property
    def code(self) -> int:
        return FILTER_CODES[self.kind]

    def reach(self, radius: float) -> float:
        """How far (texels) the filter reads from the centre texel."""
        if self.kind == "hard":
            return 1.0
        if self.kind in ("pcf", "bilinear"):
            return self.taps / 2 + 1.0
        if self.kind == "disk":
            return radius + 1.0
        return PCSS_MAX_RADIUS + 1.0

    def __str__(self) -> str:
        return "hard" if self.kind == "hard" else f"{self.kind}:{self.taps}"


def filter_of(text: str) -> ShadowFilter:
    kind, _, n = text.partition(":")
    return ShadowFilter(kind, int(n) if n else 1)


def parse_filter(value, key: str = "shadow_filter") -> str:
    """Validate a filter name and return its canonical form ('pcf16' -> 'pcf:4')."""
    if not isinstance(value, str):
        raise SceneError(f"expected a filter name, got {value!r}", key)
    text = _ALIASES.get(value.strip().lower(), value.strip().lower())
    if text == "hard":
        return text
    kind, sep, n = text.partition(":")
    if kind not in _TAP_RANGE or not sep:
        raise SceneError(f"unknown shadow filter {value!r} (expected hard, pcf4, pcf16, pcf64, "
                         "pcf:K, bilinear, bilinear:K, disk, disk:N, pcss or pcss:N)", key)
    lo, hi = _TAP_RANGE[kind]
    if not n.isdigit() or not lo <= int(n) <= hi:
        raise SceneError(f"shadow filter {value!r}: the number after ':' must be an integer "
                         f"from {lo} to {hi}", key)
    return f"{kind}:{int(n)}"


def parse_map_size(value, key: str = "shadow_map_size") -> tuple[int, int]:
    """A square size (integer) or 'WxH' / [W, H]; 4 .. 8192 texels per axis."""
    if isinstance(value, str):
        t = value.strip().lower()
        size = (int(t), int(t)) if t.isdigit() else v.size(t, key)
    elif isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise SceneError(f"expected N, 'WxH' or [W, H], got {value!r}", key)
        size = (v.integer(value[0], f"{key}[0]"), v.integer(value[1], f"{key}[1]"))
    else:
        n = v.integer(value, key)
        size = (n, n)
    for n in size:
        if not 4 <= n <= MAX_MAP:
            raise SceneError(f"shadow maps are 4 to {MAX_MAP} texels per axis, got {n}", key)
    return size


@dataclass
class ShadowFace:
    """One shadow-map face: world -> light view, its projection, and its map size."""

    view: np.ndarray
    proj: np.ndarray
    width: int
    height: int
    ortho: bool
    near: float
    far: float

    def texel_scale(self) -> float:
        """World size of one texel: per unit of depth (perspective) or absolute (ortho)."""
        return max(2.0 / (self.proj[0, 0] * self.width), 2.0 / (self.proj[1, 1] * self.height))


def scene_bounds(objects) -> np.ndarray | None:
    """(2, 3) world-space box around the objects with triangles (None if there are none)."""
    b = [o.world_bounds() for o in objects if o.mesh.triangle_count]
    if not b:
        return None
    b = np.stack(b)
    return np.stack([b[:, 0].min(0), b[:, 1].max(0)])


_CORNER_SIDES = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)])


def _corners(b: np.ndarray) -> np.ndarray:
    """The 8 corners of the (2, 3) box ``b``, x slowest, z fastest."""
    return b[_CORNER_SIDES, (0, 1, 2)]


def _up_for(d: np.ndarray) -> np.ndarray:
    return np.array([0.0, 1.0, 0.0]) if abs(d[1]) < 0.99 else np.array([1.0, 0.0, 0.0])


def _depth_range(origin, corners, forward) -> tuple[float, float]:
    far = float(max(((corners - origin) @ forward).max(), 1e-3)) * 1.02 + 1e-3
    return max(far * 1e-4, 1e-5), far


_CUBE = [((1, 0, 0), (0, -1, 0)), ((-1, 0, 0), (0, -1, 0)), ((0, 1, 0), (0, 0, 1)),
         ((0, -1, 0), (0, 0, -1)), ((0, 0, 1), (0, -1, 0)), ((0, 0, -1), (0, -1, 0))]


def light_faces(scene, light, size: tuple[int, int], reach: float, aspect: float,
                bounds=False) -> list[ShadowFace]:
    """The shadow frusta of ``light`` for ``scene`` (an empty list if nothing can cast);
    ``bounds``: scene_bounds(scene.objects), if the caller has it."""
    everything = scene_bounds(scene.objects) if bounds is False else bounds
    if everything is None:
        return []
    corners = _corners(everything)
    pos = np.asarray(light.position, float)
    if light.type == "point" or (light.type == "spot" and light.outer_cone > 60.0):
        n = max(size)
        # a little wider than 90 degrees, so filter taps near an edge stay on the face
        half = math.degrees(math.atan(1.0 + 2.0 * reach / n))
        dist = np.linalg.norm(corners - pos, axis=1).max() * 1.02 + 1e-3
        near = max(dist * 1e-4, 1e-5)
        faces = []
        for fwd, up in _CUBE:
            view = mu.look_at(pos, pos + np.asarray(fwd, float), up)
            faces.append(ShadowFace(view, mu.perspective(2 * half, 1.0, near, dist), n, n,
                                    False, near, dist))
        return faces
    if light.type == "spot":
        d = np.asarray(light.direction, float)
        view = mu.look_at(pos, pos + d, _up_for(d))
        near, far = _depth_range(pos, corners, d)
        w, h = size
        half = light.outer_cone + math.degrees(math.atan(reach * 2.0 / min(w, h)))
        half = min(half, 75.0)
        return [ShadowFace(view, mu.perspective(2 * half, w / h, near, far), w, h, False,
                           near, far)]
    return [_directional_face(scene, light, size, everything, aspect)]


def _directional_face(scene, light, size, everything, aspect) -> ShadowFace:
    d = np.asarray(light.direction, float)
    centre = everything.mean(0)
    radius = float(np.linalg.norm(everything[1] - everything[0])) / 2 + 1e-3
    origin = centre - d * radius * 2.0
    view = mu.look_at(origin, centre, _up_for(d))

    def to_light(p):
        return (view[:3, :3] @ np.asarray(p, float).T).T + view[:3, 3]

    # what the camera sees: its frustum, cut off where the scene ends
    cam = scene.camera
    cam_pos = np.asarray(cam.position, float)
    far = min(cam.far, float(np.linalg.norm(_corners(everything) - cam_pos, axis=1).max()))
    inv = np.linalg.inv(mu.perspective(cam.fov, aspect, cam.near, max(far, cam.near * 1.01))
                        @ cam.view())
    ndc = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (0.0, 1.0)])
    fr = (inv @ ndc.T).T
    frustum = to_light(fr[:, :3] / fr[:, 3:])
    receivers = scene_bounds([o for o in scene.objects if o.receive_shadows])
    if receivers is None:
        receivers = everything
    rl = to_light(_corners(receivers))
    lo = np.maximum(frustum.min(0), rl.min(0))
    hi = np.minimum(frustum.max(0), rl.max(0))
    if (lo[:2] >= hi[:2]).any():  # the camera sees no receiver: any small box will do
        lo, hi = rl.min(0), rl.max(0)
    # what can cast into that box: every caster overlapping it in x, y, whatever its depth
    z_near = hi[2]
    for o in scene.objects:
        if o.cast_shadows and o.mesh.triangle_count:
            c = to_light(_corners(o.world_bounds()))
            if (c.min(0)[:2] <= hi[:2]).all() and (c.max(0)[:2] >= lo[:2]).all():
                z_near = max(z_near, c[:, 2].max())
    pad = 1e-3 * max(float((hi - lo).max()), 1e-3)
    lo, hi = lo - pad, hi + pad
    near, farz = -(z_near + pad), -lo[2]
    w, h = size
    return ShadowFace(view, mu.orthographic(lo[0], hi[0], lo[1], hi[1], near, farz), w, h, True,
                      near, farz)
