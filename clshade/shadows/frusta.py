"""Each light's shadow frusta, fitted to the scene (no device code).

Spot lights get one perspective map (a cube of six when the cone is wider than 60 degrees),
point lights a cube of six 90-degree faces, directional lights an orthographic map fitted to
what the camera sees and to what can cast shadows into it (Williams 1978; the thesis's
T = Bias * P_light * V_light, applied here to camera eye-space positions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import mathutil as mu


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


@dataclass
class SceneBoxes:
    """A frame's world-space boxes, made once for all its lights: every object's with
    triangles (``boxes``, (n, 2, 3)), which of them receive and cast shadows, and the box
    around them all (``everything``, None if there are none)."""

    boxes: np.ndarray
    receive: np.ndarray
    cast: np.ndarray
    everything: np.ndarray | None

    @classmethod
    def of(cls, objects) -> SceneBoxes:
        objs = [o for o in objects if o.mesh.triangle_count]
        if not objs:
            return cls(np.zeros((0, 2, 3)), np.zeros(0, bool), np.zeros(0, bool), None)
        b = np.stack([o.world_bounds() for o in objs])
        return cls(b, np.array([o.receive_shadows for o in objs]),
                   np.array([o.cast_shadows for o in objs]),
                   np.stack([b[:, 0].min(0), b[:, 1].max(0)]))

    def around(self, mask) -> np.ndarray | None:
        """The box around the objects of ``mask`` (None if none)."""
        if mask.all():
            return self.everything
        if not mask.any():
            return None
        b = self.boxes[mask]
        return np.stack([b[:, 0].min(0), b[:, 1].max(0)])


_CORNER_SIDES = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)])


def _corners(b: np.ndarray) -> np.ndarray:
    """The 8 corners of the (2, 3) box ``b``, x slowest, z fastest."""
    return b[_CORNER_SIDES, (0, 1, 2)]


def _up_for(d: np.ndarray) -> tuple:
    return (0.0, 1.0, 0.0) if abs(d[1]) < 0.99 else (1.0, 0.0, 0.0)


def _depth_range(origin, corners, forward) -> tuple[float, float]:
    far = float(max(((corners - origin) @ forward).max(), 1e-3)) * 1.02 + 1e-3
    return max(far * 1e-4, 1e-5), far


_CUBE = [((1, 0, 0), (0, -1, 0)), ((-1, 0, 0), (0, -1, 0)), ((0, 1, 0), (0, 0, 1)),
         ((0, -1, 0), (0, 0, -1)), ((0, 0, 1), (0, -1, 0)), ((0, 0, -1), (0, -1, 0))]


def light_faces(scene, light, size: tuple[int, int], reach: float, aspect: float,
                boxes: SceneBoxes | None = None) -> list[ShadowFace]:
    """The shadow frusta of ``light`` for ``scene`` (an empty list if nothing can cast);
    ``boxes``: SceneBoxes.of(scene.objects), if the caller has it."""
    boxes = SceneBoxes.of(scene.objects) if boxes is None else boxes
    everything = boxes.everything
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
            view = mu.look_at(light.position, (pos + np.asarray(fwd, float)).tolist(), up)
            faces.append(ShadowFace(view, mu.perspective(2 * half, 1.0, near, dist), n, n,
                                    False, near, dist))
        return faces
    if light.type == "spot":
        d = np.asarray(light.direction, float)
        view = mu.look_at(light.position, (pos + d).tolist(), _up_for(d))
        near, far = _depth_range(pos, corners, d)
        w, h = size
        half = light.outer_cone + math.degrees(math.atan(reach * 2.0 / min(w, h)))
        half = min(half, 75.0)
        return [ShadowFace(view, mu.perspective(2 * half, w / h, near, far), w, h, False,
                           near, far)]
    return [_directional_face(scene, light, size, boxes, corners, aspect)]


#: the corners of normalised device coordinates' view volume (z from 0 to 1), homogeneous
_NDC_CORNERS = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (0.0, 1.0)])


def _directional_face(scene, light, size, boxes: SceneBoxes, corners, aspect) -> ShadowFace:
    everything = boxes.everything
    d = np.asarray(light.direction, float)
    centre = (everything[0] + everything[1]) * 0.5
    span = everything[1] - everything[0]
    radius = math.sqrt(span.dot(span)) / 2 + 1e-3
    origin = centre - d * radius * 2.0
    view = mu.look_at(origin.tolist(), centre.tolist(), _up_for(d))
    rot, shift = view[:3, :3].T, view[:3, 3]

    # what the camera sees: its frustum, cut off where the scene ends
    cam = scene.camera
    rel = corners - np.asarray(cam.position, float)
    far = min(cam.far, math.sqrt(float((rel * rel).sum(1).max())))
    inv = np.linalg.inv(mu.perspective(cam.fov, aspect, cam.near, max(far, cam.near * 1.01))
                        @ cam.view())
    fr = _NDC_CORNERS @ inv.T
    receivers = boxes.around(boxes.receive)
    if receivers is None:
        receivers = everything
    # the frustum's corners and the receivers' box's, into the light's view at once
    pts = np.concatenate([fr[:, :3] / fr[:, 3:], _corners(receivers)]) @ rot + shift
    frustum, rl = pts[:8], pts[8:]
    rlo, rhi = rl.min(0), rl.max(0)
    lo = np.maximum(frustum.min(0), rlo)
    hi = np.minimum(frustum.max(0), rhi)
    if lo[0] >= hi[0] or lo[1] >= hi[1]:  # the camera sees no receiver: any small box will do
        lo, hi = rlo, rhi
    # what can cast into that box: every caster overlapping it in x, y, whatever its depth
    z_near = float(hi[2])
    if boxes.cast.any():
        c = boxes.boxes[boxes.cast][:, _CORNER_SIDES, (0, 1, 2)] @ rot + shift  # (casters, 8, 3)
        cmin, cmax = c.min(1), c.max(1)
        over = ((cmin[:, 0] <= hi[0]) & (cmin[:, 1] <= hi[1])
                & (cmax[:, 0] >= lo[0]) & (cmax[:, 1] >= lo[1]))
        if over.any():
            z_near = max(z_near, float(cmax[over, 2].max()))
    lo, hi = lo.tolist(), hi.tolist()
    pad = 1e-3 * max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-3)
    lo, hi = [v - pad for v in lo], [v + pad for v in hi]
    near, farz = -(z_near + pad), -lo[2]
    w, h = size
    return ShadowFace(view, mu.orthographic(lo[0], hi[0], lo[1], hi[1], near, farz), w, h, True,
                      near, farz)
