"""Triangle meshes: built-in primitives and files loaded through trimesh.

A Mesh holds float32 positions (V, 3), float32 normals (V, 3) and uint32 faces (F, 3),
counter-clockwise seen from outside (OpenGL's front faces).  Arrays are read-only, so a mesh
can be shared by objects and cached on the device by identity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import validate as v
from ..errors import SceneError


@dataclass(frozen=True, eq=False)
class Mesh:
    """Triangles: positions (V, 3), normals (V, 3), faces (F, 3) vertex indices, counter-
    clockwise seen from the front; ``colors`` (V, 3) linear RGB in [0, 1] per vertex, which
    multiply the material's diffuse and ambient colours (None: none); ``uvs`` (V, 2) texture
    coordinates, (0, 0) the image's bottom-left corner (clshade.scene.textures; None: none).
    """

    positions: np.ndarray
    normals: np.ndarray
    faces: np.ndarray
    name: str = ""
    colors: np.ndarray | None = None
    uvs: np.ndarray | None = None

    def __post_init__(self) -> None:
        p = np.ascontiguousarray(self.positions, dtype=np.float32)
        n = np.ascontiguousarray(self.normals, dtype=np.float32)
        f = np.ascontiguousarray(self.faces, dtype=np.int64)
        what = f"mesh {self.name!r}" if self.name else "mesh"
        if p.ndim != 2 or p.shape[1] != 3 or n.shape != p.shape:
            raise SceneError(f"{what}: positions and normals must both be (V, 3)")
        if f.size == 0:
            f = f.reshape(0, 3)
        if f.ndim != 2 or f.shape[1] != 3:
            raise SceneError(f"{what}: faces must be (F, 3)")
        if not np.isfinite(p).all():
            raise SceneError(f"{what}: positions contain NaN or infinity")
        if len(f) and (f.min() < 0 or f.max() >= len(p)):
            raise SceneError(f"{what}: a face refers to a vertex that does not exist")
        n = np.where(np.isfinite(n), n, 0.0).astype(np.float32)
        arrays = [("positions", p), ("normals", n), ("faces", f.astype(np.uint32))]
        if self.colors is not None:
            c = np.ascontiguousarray(self.colors, dtype=np.float32)
            if c.shape != p.shape:
                raise SceneError(f"{what}: colors must be (V, 3) like the positions")
            if not np.isfinite(c).all() or c.min() < 0.0 or c.max() > 1.0:
                raise SceneError(f"{what}: colors must be finite, in [0, 1]")
            arrays.append(("colors", c))
        if self.uvs is not None:
            uv = np.ascontiguousarray(self.uvs, dtype=np.float32)
            if uv.shape != (len(p), 2):
                raise SceneError(f"{what}: uvs must be (V, 2), one pair per vertex")
            if not np.isfinite(uv).all():
                raise SceneError(f"{what}: uvs contain NaN or infinity")
            arrays.append(("uvs", uv))
        for name, a in arrays:
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        # the arrays are read-only, so the bounds are computed once (renderers ask per frame)
        b = (np.stack([p.min(0), p.max(0)]).astype(float) if len(p) else np.zeros((2, 3)))
        b.setflags(write=False)
        object.__setattr__(self, "_bounds", b)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) [min, max] of the positions, in the mesh's own frame (zeros if empty)."""
        return self._bounds

    @property
    def triangle_count(self) -> int:
        return len(self.faces)


def smooth_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals (zero where a vertex touches only degenerate faces)."""
    p = positions.astype(np.float64)
    fn = np.cross(p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 0]])
    n = np.zeros_like(p)
    for k in range(3):
        np.add.at(n, faces[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


# ---------------------------------------------------------------------------- primitives

def _grid_indices(rows: int, cols: int) -> np.ndarray:
    """Two counter-clockwise triangles per cell of a (rows+1) x (cols+1) vertex grid."""
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = (r * (cols + 1) + c).ravel()
    b, d = a + 1, a + cols + 1
    e = d + 1
    return np.concatenate([np.stack([a, d, b], 1), np.stack([b, d, e], 1)])


def sphere(radius: float = 1.0, segments: int = 48, rings: int = 24) -> Mesh:
    """UV sphere about the origin; normals are exact (position / radius)."""
    th = np.linspace(0.0, math.pi, rings + 1)[:, None]       # from +y down
    ph = np.linspace(0.0, 2 * math.pi, segments + 1)[None, :]
    n = np.stack(np.broadcast_arrays(np.sin(th) * np.sin(ph), np.cos(th) + 0 * ph,
                                     np.sin(th) * np.cos(ph)), -1).reshape(-1, 3)
    f = _grid_indices(rings, segments)
    cells = len(f) // 2  # first half: (a, d, b) triangles, second half: (b, d, e)
    ring = np.arange(len(f)) % cells // segments
    keep = ~(((np.arange(len(f)) < cells) & (ring == 0))  # degenerate at the north pole
             | ((np.arange(len(f)) >= cells) & (ring == rings - 1)))  # and at the south pole
    # longitude and latitude (equirectangular), the seam's column doubled
    uv = np.stack(np.broadcast_arrays(ph / (2 * math.pi), 1.0 - th / math.pi), -1)
    return Mesh(n * radius, n, f[keep], "sphere", uvs=uv.reshape(-1, 2))


def plane(size=10.0, subdivisions: int = 1) -> Mesh:
    """A square (or size = [x, z]) in the XZ plane facing +y, cut into subdivisions^2 cells."""
    sx, sz = (size, size) if np.isscalar(size) else size
    u = np.linspace(-0.5, 0.5, subdivisions + 1)
    z, x = np.meshgrid(u * sz, u * sx, indexing="ij")
    p = np.stack([x, np.zeros_like(x), z], -1).reshape(-1, 3)
    n = np.tile([0.0, 1.0, 0.0], (len(p), 1))
    # the image lies on the plane seen from above with +z towards the viewer: u along +x,
    # v along -z
    uv = np.stack([p[:, 0] / sx + 0.5, 0.5 - p[:, 2] / sz], -1)
    # rows run along +z; (a, d, b) is counter-clockwise seen from +y
    return Mesh(p, n, _grid_indices(subdivisions, subdivisions), "plane", uvs=uv)


def cube(size: float = 1.0) -> Mesh:
    """An axis-aligned cube of edge ``size`` about the origin, with flat face normals; each
    face has the whole texture, upright."""
    h = size / 2.0
    ps, ns, fs, uvs = [], [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            nrm = np.zeros(3)
            nrm[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            w = np.cross(nrm, u)
            base = len(ps)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                ps.append(h * (nrm + a * u + b * w))
                ns.append(nrm)
                uvs.append(((a + 1) / 2, (b + 1) / 2))
            fs += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return Mesh(np.array(ps), np.array(ns), np.array(fs), "cube", uvs=np.array(uvs))


def torus(major_radius: float = 1.0, minor_radius: float = 0.3, segments: int = 48,
          sides: int = 24) -> Mesh:
    """A torus about the y axis; exact normals."""
    u = np.linspace(0.0, 2 * math.pi, segments + 1)[:, None]  # around y
    w = np.linspace(0.0, 2 * math.pi, sides + 1)[None, :]     # around the tube
    cu, su, cw, sw = np.cos(u), np.sin(u), np.cos(w), np.sin(w)
    n = np.stack(np.broadcast_arrays(cw * su, sw + 0 * u, cw * cu), -1)
    centre = np.stack(np.broadcast_arrays(major_radius * su, 0 * u + 0 * w, major_radius * cu), -1)
    p = centre + minor_radius * n
    uv = np.stack(np.broadcast_arrays(u / (2 * math.pi), w / (2 * math.pi)), -1)
    return Mesh(p.reshape(-1, 3), n.reshape(-1, 3), _grid_indices(segments, sides),
                "torus", uvs=uv.reshape(-1, 2))


def cylinder(radius: float = 0.5, height: float = 1.0, segments: int = 48,
             caps: bool = True) -> Mesh:
    """A cylinder about the y axis from -height/2 to height/2, smooth side, flat caps."""
    a = np.linspace(0.0, 2 * math.pi, segments + 1)
    ring = np.stack([np.sin(a), np.zeros_like(a), np.cos(a)], -1)
    y = np.array([[0.0, height / 2, 0.0]])
    ps = [ring * radius + y, ring * radius - y]
    ns = [ring, ring]
    around = (a / (2 * math.pi))[:, None]  # u around the side, v up it
    uvs = [np.hstack([around, np.ones_like(around)]), np.hstack([around, np.zeros_like(around)])]
    top, bot = np.arange(segments), np.arange(segments) + segments + 1
    fs = [np.stack([top, bot, top + 1], 1), np.stack([top + 1, bot, bot + 1], 1)]
    if caps:
        for sign in (1.0, -1.0):
            base = sum(len(q) for q in ps)
            ps += [np.array([[0.0, sign * height / 2, 0.0]]), ring * radius + sign * y]
            ns += [np.tile([0.0, sign, 0.0], (segments + 2, 1))]
            disc = np.vstack([[0.0, 0.0], ring[:, [0, 2]]])  # the cap's disc, projected
            uvs.append(np.stack([0.5 + 0.5 * disc[:, 0], 0.5 - 0.5 * sign * disc[:, 1]], -1))
            i = np.arange(segments) + base + 1
            c = np.full(segments, base)
            fs.append(np.stack([c, i, i + 1], 1) if sign > 0 else np.stack([c, i + 1, i], 1))
    return Mesh(np.concatenate(ps), np.concatenate(ns), np.concatenate(fs), "cylinder",
                uvs=np.concatenate(uvs))


PRIMITIVES = {
    "sphere": (sphere, {"radius": "pos", "segments": "int3", "rings": "int2"}),
    "plane": (plane, {"size": "pos_or_pair", "subdivisions": "int1"}),
    "cube": (cube, {"size": "pos"}),
    "torus": (torus, {"major_radius": "pos", "minor_radius": "pos", "segments": "int3",
                      "sides": "int3"}),
    "cylinder": (cylinder, {"radius": "pos", "height": "pos", "segments": "int3",
                            "caps": "bool"}),
}
MAX_TESSELLATION = 4096


def _param(kind: str, value, key: str):
    if kind == "pos":
        return v.number(value, key, lo=0.0, lo_open=True)
    if kind == "pos_or_pair":
        if isinstance(value, (list, tuple)):
            return v.vec(value, key, 2, lo=1e-30)
        return v.number(value, key, lo=0.0, lo_open=True)
    if kind == "bool":
        return v.boolean(value, key)
    return v.integer(value, key, lo=int(kind[-1]), hi=MAX_TESSELLATION)


def primitive(name: str, **params) -> Mesh:
    """A built-in primitive by name with its parameters checked (see PRIMITIVES)."""
    if name not in PRIMITIVES:
        raise SceneError(f"unknown primitive {name!r} (expected {', '.join(PRIMITIVES)}, "
                         "or a mesh file path)")
    fn, spec = PRIMITIVES[name]
    for k in params:
        if k not in spec:
            raise SceneError(f"unknown parameter for {name}; expected {', '.join(spec)}", k)
    return fn(**{k: _param(spec[k], val, k) for k, val in params.items()})
