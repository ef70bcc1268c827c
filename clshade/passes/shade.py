"""Per-pixel lighting (kernels/shade.cl): the Phong equation at every sample from the
G-buffer (shade_pixels), or straight from the visibility buffer into the 8-bit image where
nothing reads the G-buffer (shade_visible: G-buffer, lighting and resolve in one kernel)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .common import float4, shader_inserts
from .lighting import SHADING_UPLOADS, ShadingPass, shading_args, shading_reads


@dataclass(eq=False)
class ShadePass(ShadingPass):
    def encode(self, fc) -> None:
        n = fc.n
        maps = (fc.buf("gb_maps"),) if self.entry == ("shade_pixels_mapped",) else ()
        fc.launch("shade.cl", self.entry[0], (n,), fc.local(n), fc.buf("gb_normal"),
                  fc.buf("gb_pos"), fc.buf("gb_obj"), *shading_args(fc), np.int32(fc.w),
                  *maps, fc.buf("color"), defines=self.defines,
                  inserts=shader_inserts(fc.settings, "pixel_shader"))


@dataclass(eq=False)
class ShadeVisiblePass(ShadingPass):
    banded = True

    def encode(self, fc) -> None:
        st, n = fc.settings, fc.n
        out, after = fc.image_target(3 * n)
        fc.check("out_u8")  # the image (image_target picks its buffer)
        offset, size = fc.rows(fc.w)  # (supersampling 1: a sample a pixel)
        ev = fc.launch("shade.cl", "shade_visible", size, fc.local(size[0]), fc.buf("vis_id"),
                       fc.buf("setup"), fc.buf("tris"), fc.buf("eye_pos"), fc.buf("eye_nrm"),
                       *shading_args(fc), float4(st.background), np.int32(1 if st.srgb else 0),
                       np.int32(fc.w), out, wait_for=after, defines=self.defines,
                       inserts=shader_inserts(st, "pixel_shader"),
                       offset=offset if fc.band else None)
        fc.set_image(out, ev)


def shade_pass(defines: dict, text: str, atlas_layout, maps: bool = False) -> ShadePass:
    """``maps``: the specular and emission maps' texels, in 'gb_maps' (shade_pixels_mapped)."""
    tint = ("color",) if "VERTEX_TINT" in defines else ()  # the tinting colours, in 'color'
    entry, extra = ("shade_pixels_mapped", ("gb_maps",)) if maps else ("shade_pixels", ())
    return ShadePass("shade", "shade.cl", (entry,), "per pixel; " + text, defines,
                     reads=("gb_normal", "gb_pos", "gb_obj") + tint + extra
                     + shading_reads(defines),
                     writes=("color",), uploads=SHADING_UPLOADS, atlas_layout=atlas_layout)


def shade_visible_pass(defines: dict, text: str, srgb: bool, atlas_layout) -> ShadeVisiblePass:
    return ShadeVisiblePass(
        "shade", "shade.cl", ("shade_visible",),
        "per pixel, from the visibility buffer (no G-buffer), "
        f"{'sRGB' if srgb else 'linear'} 8-bit output; " + text, defines,
        reads=("vis_id", "setup", "tris", "eye_pos", "eye_nrm") + shading_reads(defines),
        writes=("out_u8",), uploads=SHADING_UPLOADS, atlas_layout=atlas_layout)
