"""Per-pixel lighting (kernels/shade.cl): the Phong equation at every sample from the
G-buffer (shade_pixels), or straight from the visibility buffer into the 8-bit image where
nothing reads the G-buffer (shade_visible: G-buffer, lighting and resolve in one kernel)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..codes import SHADOW_FILTER
from .common import float4, shader_inserts
from .lighting import SHADING_UPLOADS, ShadingPass, shading_args, shading_reads


@dataclass(eq=False)
class ShadePass(ShadingPass):
    def encode(self, fc) -> None:
        n = fc.n
        maps = (fc.buf("gb_maps"),) if self.entry == ("shade_pixels_mapped",) else ()
        lanes = self.defines.get("SHADE_LANES")
        if lanes:  # a work-item a run of lanes samples of a row (lighting_scalar.h)
            n = n // fc.w * -(-fc.w // lanes)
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
        lanes = self.defines.get("SHADE_LANES")
        # (supersampling 1: a sample a pixel); lanes: a work-item a run of a row's pixels
        offset, size = fc.rows(-(-fc.w // lanes) if lanes else fc.w)
        ev = fc.launch("shade.cl", "shade_visible", size, fc.local(size[0]), fc.buf("vis_id"),
                       fc.buf("setup"), fc.buf("tris"), fc.buf("eye_pos"), fc.buf("eye_nrm"),
                       *shading_args(fc), float4(st.background), np.int32(1 if st.srgb else 0),
                       np.int32(fc.w), out, wait_for=after, defines=self.defines,
                       inserts=shader_inserts(st, "pixel_shader"),
                       offset=offset if fc.band else None)
        fc.set_image(out, ev)


def lanes_refused(defines: dict, maps: bool = False) -> str | None:
    """Why the scalar lanes (lighting_scalar.h) do not cover a frame with lighting
    ``defines`` (``maps``: specular or emission maps), for --explain; None where they do."""
    if "USER_PIXEL_SHADER" in defines:
        return "a user pixel shader"
    if "SHADOW_MASK" in defines and defines["SHADOW_FILTER"] not in (
            SHADOW_FILTER["hard"], SHADOW_FILTER["pcf"]):
        kind = {v: k for k, v in SHADOW_FILTER.items()}[defines["SHADOW_FILTER"]]
        return f"the {kind} shadow filter (hard and PCF only)"
    if maps:
        return "specular or emission maps"
    return None


def scalar_lanes(defines: dict, lanes: int, maps: bool = False) -> int:
    """The samples a work-item shades in scalar components (lighting_scalar.h) for a frame
    with lighting ``defines`` on a device whose profile asks ``lanes``; 0 where that
    kernel does not cover the frame (lanes_refused)."""
    return 0 if not lanes or lanes_refused(defines, maps) else lanes


def _lanes_text(defines: dict, lanes: int, maps: bool, what: str) -> str:
    """--explain's words for the kernel variant: lanes and where they come from, or why a
    device with lanes shades this frame a sample at a time (nothing where it has none)."""
    if not lanes:
        return ""
    why = lanes_refused(defines, maps)
    if why:
        return f"a {what} a work-item, not in the profile's {lanes} scalar lanes: {why}; "
    return f"scalar, {lanes} {what}s a work-item (the profile's shade_lanes); "


def shade_pass(defines: dict, text: str, atlas_layout, maps: bool = False,
               lanes: int = 0) -> ShadePass:
    """``maps``: the specular and emission maps' texels, in 'gb_maps' (shade_pixels_mapped);
    ``lanes``: the profile's shade_lanes (scalar_lanes)."""
    tint = ("color",) if "VERTEX_TINT" in defines else ()  # the tinting colours, in 'color'
    entry, extra = ("shade_pixels_mapped", ("gb_maps",)) if maps else ("shade_pixels", ())
    text = _lanes_text(defines, lanes, maps, "sample") + text
    lanes = scalar_lanes(defines, lanes, maps)
    if lanes:
        defines = {**defines, "SCALAR_SHADING": 1, "SHADE_LANES": lanes}
    return ShadePass("shade", "shade.cl", (entry,), "per pixel; " + text, defines,
                     reads=("gb_normal", "gb_pos", "gb_obj") + tint + extra
                     + shading_reads(defines),
                     writes=("color",), uploads=SHADING_UPLOADS, atlas_layout=atlas_layout)


def shade_visible_pass(defines: dict, text: str, srgb: bool, atlas_layout,
                       lanes: int = 0) -> ShadeVisiblePass:
    """``lanes``: the profile's shade_lanes (scalar_lanes)."""
    text = _lanes_text(defines, lanes, False, "pixel") + text
    lanes = scalar_lanes(defines, lanes)
    if lanes:
        defines = {**defines, "SCALAR_SHADING": 1, "SHADE_LANES": lanes}
    return ShadeVisiblePass(
        "shade", "shade.cl", ("shade_visible",),
        "per pixel, from the visibility buffer (no G-buffer), "
        f"{'sRGB' if srgb else 'linear'} 8-bit output; " + text, defines,
        reads=("vis_id", "setup", "tris", "eye_pos", "eye_nrm") + shading_reads(defines),
        writes=("out_u8",), uploads=SHADING_UPLOADS, atlas_layout=atlas_layout)
