"""Shadow maps read back from the atlas (Renderer.shadow_maps; the thesis's Fig. 11)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ShadowMap:
    """One light's shadow map.

    light    index of the light among the scene's lights that emit anything
    depth    (faces, H, W) float32 z_ndc as stored: reversed (1 near, 0 far), -1 where empty
    linear   (faces, H, W) float32 distance along the light's axis, inf where empty
    faces    the ShadowFace frusta (view and projection matrices, near, far)
    """

    light: int
    depth: np.ndarray
    linear: np.ndarray
    faces: list


def read_shadow_maps(fc) -> list[ShadowMap]:
    """The maps a finished frame rendered, per light, with their linear depths."""
    layout = fc.shared.get("shadow_layout")
    if layout is None:
        return []
    gpu, atlas = fc.gpu, fc.pool["shadow_atlas"]
    out: dict[int, list] = {}
    for s, f, off in layout.faces:
        depth = np.empty(f.width * f.height, np.float32)
        gpu.cl.enqueue_copy(gpu.queue, depth, atlas, src_offset=4 * off)
        out.setdefault(s.light, []).append((f, depth.reshape(f.height, f.width)))
    maps = []
    for light, faces in out.items():
        depth = np.stack([d for _, d in faces])
        linear = np.full(depth.shape, np.inf, np.float32)
        for k, (f, d) in enumerate(faces):
            hit = d >= 0
            z = d[hit].astype(np.float64)
            linear[k][hit] = (f.far - z * (f.far - f.near) if f.ortho
                              else f.near * f.far / (z * (f.far - f.near) + f.near))
        maps.append(ShadowMap(light, depth, linear, [f for f, _ in faces]))
    return maps
