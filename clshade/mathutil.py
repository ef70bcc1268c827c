"""Host-side matrix maths (float64), all row-major and acting on column vectors."""

from __future__ import annotations

import math

import numpy as np


def translate(t) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = t
    return m


def scale(s) -> np.ndarray:
    return np.diag([s[0], s[1], s[2], 1.0])


def rotate_xyz(degrees) -> np.ndarray:
    """Rotation about X, then Y, then Z (so R = Rz @ Ry @ Rx), angles in degrees."""
    ax, ay, az = (np.float64(math.radians(float(a))) for a in degrees)
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    rx = np.array([[1, 0, 0, 0], [0, cx, -sx, 0], [0, sx, cx, 0], [0, 0, 0, 1]])
    ry = np.array([[cy, 0, sy, 0], [0, 1, 0, 0], [-sy, 0, cy, 0], [0, 0, 0, 1]])
    rz = np.array([[cz, -sz, 0, 0], [sz, cz, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    return rz @ ry @ rx


def cross3(a, b) -> np.ndarray:
    """a x b for two 3-vectors: np.cross's result, at a tenth of its cost on one pair."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]], dtype=np.float64)


def look_at(eye, target, up) -> np.ndarray:
    """The view matrix of gluLookAt: eye at the origin looking down -z, ``up`` towards +y.
    (In Python floats: a frame builds a handful, and numpy costs more on 3-vectors.)"""
    ex, ey, ez = (float(c) for c in eye)
    ux, uy, uz = (float(c) for c in up)
    fx, fy, fz = (float(t) - e for t, e in zip(target, (ex, ey, ez), strict=True))
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    fx, fy, fz = fx / n, fy / n, fz / n
    sx, sy, sz = fy * uz - fz * uy, fz * ux - fx * uz, fx * uy - fy * ux
    n = math.sqrt(sx * sx + sy * sy + sz * sz)
    sx, sy, sz = sx / n, sy / n, sz / n
    vx, vy, vz = sy * fz - sz * fy, sz * fx - sx * fz, sx * fy - sy * fx
    return np.array([[sx, sy, sz, -(sx * ex + sy * ey + sz * ez)],
                     [vx, vy, vz, -(vx * ex + vy * ey + vz * ez)],
                     [-fx, -fy, -fz, fx * ex + fy * ey + fz * ez],
                     [0.0, 0.0, 0.0, 1.0]])


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Reversed-Z perspective projection: z_ndc = 1 at ``near``, 0 at ``far``.

    x and y map as in gluPerspective; depth is D3D's [0, 1] range, reversed, which keeps
    float32 depth precise at large far/near ratios.
    """
    f = 1.0 / np.tan(np.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = near / (far - near)
    m[2, 3] = near * far / (far - near)
    m[3, 2] = -1.0
    return m


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """Reversed-Z orthographic projection (z_ndc = 1 at ``near``, 0 at ``far``)."""
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[0, 3] = -(right + left) / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[1, 3] = -(top + bottom) / (top - bottom)
    m[2, 2] = 1.0 / (far - near)
    m[2, 3] = far / (far - near)
    return m


def normal_matrix(modelview: np.ndarray) -> np.ndarray:
    """4x4 whose upper 3x3 is the inverse-transpose of the modelview's (gl_NormalMatrix)."""
    m = np.eye(4)
    m[:3, :3] = np.linalg.inv(modelview[:3, :3]).T
    return m
