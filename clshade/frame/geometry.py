"""The scene's meshes and textures on the device: concatenated once per distinct set."""

from __future__ import annotations

import numpy as np

from ..gpu import structs


class Geometry:
    """Uploads the concatenated meshes ('positions', 'normals', 'vertex_obj', 'tris',
    'caster_tris') when a frame's set of meshes differs from the last one's."""

    def __init__(self, pool) -> None:
        self.pool = pool
        self._key = None
        self._meshes: list = []
        self.ncasters = 0
        #: per object: its box (N, 2, 3) in its own frame, and (first, count) of its
        #: triangles in 'tris' and in 'caster_tris' (count 0: none there)
        self.bounds = np.zeros((0, 2, 3))
        self.tri_runs = self.caster_runs = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        self._tex_key = None
        self._textures: list = []
        self.textures: list = []  # the scene's distinct textures, in their 'tex' order

    def invalidate(self) -> None:
        """Forget the upload (something else wrote the 'tris' buffer)."""
        self._key = None

    def _upload_colours(self, meshes, nv: int, nt: int) -> None:
        """'vertex_colors' (white for meshes without) and 'face_colors', the mean of each
        triangle's three."""
        col = np.ones((max(nv, 1), 4), np.float32)
        fcol = np.ones((max(nt, 1), 4), np.float32)
        v0 = t0 = 0
        for m in meshes:
            n, t = len(m.positions), m.triangle_count
            if m.colors is not None:
                col[v0:v0 + n, :3] = m.colors
                fcol[t0:t0 + t, :3] = m.colors[m.faces].mean(axis=1)
            v0, t0 = v0 + n, t0 + t
        self.pool.upload("vertex_colors", col)
        self.pool.upload("face_colors", fcol)

    def upload(self, scene) -> tuple[int, int, int]:
        """(vertices, triangles, shadow-casting triangles) of ``scene``, uploaded if new."""
        key = tuple((id(o.mesh), o.cast_shadows, o.mirrored) for o in scene.objects)
        # (a mesh's colours are part of it: the same mesh object, the same colours)
        meshes = [o.mesh for o in scene.objects]
        nv = sum(len(m.positions) for m in meshes)
        nt = sum(m.triangle_count for m in meshes)
        if key != self._key:
            pos = np.zeros((max(nv, 1), 4), np.float32)
            nrm = np.zeros((max(nv, 1), 4), np.float32)
            vobj = np.zeros(max(nv, 1), np.uint32)
            tris = np.zeros((max(nt, 1), 4), np.uint32)
            v0 = t0 = 0
            for i, (o, m) in enumerate(zip(scene.objects, meshes, strict=True)):
                n, t = len(m.positions), m.triangle_count
                pos[v0:v0 + n, :3], nrm[v0:v0 + n, :3] = m.positions, m.normals
                vobj[v0:v0 + n] = i
                # a mirroring transform turns counter-clockwise triangles clockwise: wound
                # the other way, they stay front faces for culling and two-sided lighting
                faces = m.faces[:, [0, 2, 1]] if o.mirrored else m.faces
                tris[t0:t0 + t, :3] = faces + v0
                tris[t0:t0 + t, 3] = i
                v0, t0 = v0 + n, t0 + t
            casters = np.concatenate(
                [np.full(m.triangle_count, o.cast_shadows)
                 for o, m in zip(scene.objects, meshes, strict=True)]
                or [np.zeros(0, bool)])
            ctris = tris[: len(casters)][casters] if nt else tris[:0]
            count = np.array([m.triangle_count for m in meshes], np.int64)
            cast = np.array([o.cast_shadows for o in scene.objects], bool)
            ccount = np.where(cast, count, 0)
            self.tri_runs = (np.cumsum(count) - count, count)
            self.caster_runs = (np.cumsum(ccount) - ccount, ccount)
            self.bounds = (np.stack([m.bounds for m in meshes]) if meshes
                           else np.zeros((0, 2, 3)))
            self.ncasters = len(ctris)
            for name, a in (("positions", pos), ("normals", nrm), ("vertex_obj", vobj),
                            ("tris", tris), ("caster_tris", ctris)):
                self.pool.upload(name, a)
            if any(m.colors is not None for m in meshes):
                self._upload_colours(meshes, nv, nt)
            if any(m.uvs is not None for m in meshes):
                uv = np.zeros((max(nv, 1), 2), np.float32)
                v0 = 0
                for m in meshes:
                    if m.uvs is not None:
                        uv[v0:v0 + len(m.uvs)] = m.uvs
                    v0 += len(m.positions)
                self.pool.upload("uvs", uv)
            self._key = key
            # hold the meshes: while they live their id()s cannot be reused by new meshes
            # (a freed mesh's id going to a new one would leave the old geometry in place)
            self._meshes = meshes
        self._upload_textures(scene)
        return nv, nt, self.ncasters

    def _upload_textures(self, scene) -> None:
        """'tex', 'tex_levels' and 'texels' (texture.h) of the scene's textures, if new."""
        textures = structs.distinct_textures([o.material for o in scene.objects])
        key = tuple(id(t) for t in textures)
        self.textures = textures
        if not textures or key == self._tex_key:
            return
        tex, levels, texels = structs.pack_textures(textures)
        for name, a in (("tex", tex), ("tex_levels", levels), ("texels", texels)):
            self.pool.upload(name, a)
        self._tex_key, self._textures = key, textures  # (held, so their ids stay theirs)
