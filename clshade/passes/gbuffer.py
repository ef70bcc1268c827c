"""The G-buffer (kernels/gbuffer.cl): perspective-correct depth, eye-space normal and
position, object and triangle of every sample, from the visibility buffer."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..codes import COLOR_MODE
from ..frame.graph import Pass

GBUFFER = ("gb_depth", "gb_normal", "gb_pos", "gb_obj", "gb_tri", "color")


@dataclass(eq=False)
class GBufferPass(Pass):
    mode: str = "none"  # the lit colour carried in: none, gouraud (per vertex), flat

    def encode(self, fc) -> None:
        n = fc.n
        out = [fc.buf(k, b * n) for k, b in zip(GBUFFER, (4, 16, 16, 4, 4, 16), strict=True)]
        depth, normal, pos, obj, tri, color = out
        # per-pixel modes carry no colour in (the kernel leaves 'vcolor' unread), or the
        # vertex colours that tint the materials (interpolated like Gouraud's colours)
        if "vertex_colors" in self.reads:
            vcolor = fc.buf("vertex_colors")
        else:
            vcolor = fc.buf("vcolor") if "vcolor" in self.reads else fc.pool.get("vcolor", 16)
        fc.launch("gbuffer.cl", "build_gbuffer", (n,), fc.local(n), fc.buf("vis_id"),
                  fc.buf("setup"), fc.buf("tris"), fc.buf("eye_pos"), fc.buf("eye_nrm"),
                  vcolor, np.int32(COLOR_MODE[self.mode]), np.int32(fc.w), depth, normal, pos,
                  obj, tri, color, defines=self.defines or None)


def gbuffer_pass(shading: str, tint: bool = False, ahead: dict | None = None) -> GBufferPass:
    """``tint``: per-pixel shading of meshes with vertex colours, carried in 'color';
    ``ahead``: the prefetch define (clshade.pipeline.prefetch_defines)."""
    mode = shading if shading in ("gouraud", "flat") else "none"
    reads = ("vis_id", "setup", "tris", "eye_pos", "eye_nrm")
    if mode != "none":
        reads += ("vcolor",)
    elif tint:
        mode, reads = "gouraud", reads + ("vertex_colors",)
    return GBufferPass("gbuffer", "gbuffer.cl", ("build_gbuffer",),
                       "depth, normal, eye position" + (", vertex colour" if tint else ""),
                       dict(ahead or {}), reads=reads, writes=GBUFFER, mode=mode)
