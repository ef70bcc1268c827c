"""The vertex processor (kernels/vertex.cl): model -> eye -> clip, one work-item a vertex."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..frame.context import stack_models
from ..frame.graph import Pass
from ..gpu import structs
from .common import shader_inserts


def object_xforms(scene, view: np.ndarray, normals: bool = True,
                  models: np.ndarray | None = None) -> np.ndarray:
    """ObjectXform per object for transform_vertices; without ``normals`` (shadow passes,
    which use positions alone) the normal matrices are left zero.  ``models``: the objects'
    model matrices stacked (FrameContext.model_matrices()), where the caller has them."""
    xf = np.zeros(max(1, len(scene.objects)), structs.OBJECT_XFORM)
    if not scene.objects:
        return xf
    if models is None:
        models = stack_models(scene.objects)
    # composed in float64: camera-relative, precise
    mv = view @ models
    n = len(mv)
    xf["modelview"][:n] = mv.reshape(n, 16)
    if normals:  # gl_NormalMatrix: the inverse transpose of each upper 3x3
        nm = np.zeros((n, 4, 4))
        nm[:, :3, :3] = np.linalg.inv(mv[:, :3, :3]).transpose(0, 2, 1)
        nm[:, 3, 3] = 1.0
        xf["normal"][:n] = nm.reshape(n, 16)
    return xf


def vertex_defines(settings) -> dict:
    return {"USER_VERTEX_SHADER": 1} if settings.vertex_shader else {}


@dataclass(eq=False)
class VertexPass(Pass):
    """The camera's vertex pass: eye-space positions and normals, clip-space positions."""

    def prepare(self, fc) -> None:
        fc.stage("xforms", object_xforms(fc.scene, fc.view, models=fc.model_matrices()))
        fc.stage("projection", structs.mat4(fc.proj))

    def encode(self, fc) -> None:
        nv = fc.nv
        out = [fc.buf(k, 16 * nv) for k in ("eye_pos", "eye_nrm", "clip")]
        if nv:
            fc.launch_items("vertex.cl", "transform_vertices", nv, fc.buf("positions"),
                            fc.buf("normals"), fc.buf("vertex_obj"), fc.buf("xforms"),
                            fc.buf("projection"), *out, np.uint32(nv), fc.t_now,
                            defines=self.defines or None,
                            inserts=shader_inserts(fc.settings, "vertex_shader"))


def vertex_pass(scene, settings) -> VertexPass:
    verts = sum(len(o.mesh.positions) for o in scene.objects)
    vs = settings.vertex_shader
    return VertexPass(
        "vertex", "vertex.cl", ("transform_vertices",),
        f"{verts} vertices" + (f"; vertex shader {Path(vs).name}" if vs else ""),
        vertex_defines(settings),
        reads=("positions", "normals", "vertex_obj"), writes=("eye_pos", "eye_nrm", "clip"),
        uploads=("xforms", "projection"))
