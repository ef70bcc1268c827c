"""The lighting equation's specialisation for a scene (lighting.h's defines), the frame's
lights and materials, and per-vertex (Gouraud) or per-face (flat) lighting (shade.cl)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..codes import (
    LIGHT_KIND,
    MODE_TERMS,
    SHADOW_FILTER,
    SPECULAR_MODEL,
    TERM_AMBIENT,
    TERM_DIFFUSE,
    TERM_SPECULAR,
)
from ..frame.graph import Pass
from ..gpu import structs
from ..scene.lights import active_lights, nonzero, shadow_lights
from ..shadows.filters import ShadowFilter, filter_of
from .common import float4, shader_inserts

#: what the shading passes read: lights, materials and the shadow maps
SHADING_UPLOADS = ("lights", "materials", "shadow_faces")


def lighting_defines(scene, shading: str, settings=None) -> tuple[dict, list]:
    """Compile-time specialisation of lighting.h for this scene and mode: the light count
    and kinds, the terms that can be non-zero, the specular model, the shadow filter."""
    st = settings or scene.render
    lights = active_lights(scene)
    mats = [o.material for o in scene.objects]
    terms = MODE_TERMS[shading]
    if not (any(nonzero(m.emission) for m in mats)
            or (any(nonzero(m.ambient) for m in mats)
                and (nonzero(scene.ambient) or any(nonzero(lt.ambient) for lt in lights)))):
        terms &= ~TERM_AMBIENT
    if not (any(nonzero(m.diffuse) for m in mats) and any(nonzero(lt.diffuse) for lt in lights)):
        terms &= ~TERM_DIFFUSE
    if not (any(nonzero(m.specular) for m in mats)
            and any(nonzero(lt.specular) for lt in lights)):
        terms &= ~TERM_SPECULAR
    kinds = 0
    for i, lt in enumerate(lights):
        kinds |= LIGHT_KIND[lt.type] << (2 * i)
    defines = {"NUM_LIGHTS": len(lights), "LIGHT_KINDS": f"{kinds:#x}UL", "TERMS": terms,
               "SPECULAR_MODEL": SPECULAR_MODEL["blinn" if shading == "blinn" else "phong"]}
    mask = sum(1 << i for i in shadow_lights(scene))
    if mask:
        f = filter_of(st.shadow_filter)
        defines.update(SHADOW_MASK=f"{mask:#x}UL", SHADOW_FILTER=f.code, SHADOW_TAPS=f.taps)
        if f.kind == "disk":
            defines["SHADOW_RADIUS"] = f"{st.shadow_radius!r}f"
    if all(float(m.shininess).is_integer() and 0 <= m.shininess < 256 for m in mats):
        defines["SHININESS_WHOLE"] = 1  # spec_pow's squarings alone
    if shading == "shadow":
        defines["SHADOW_ONLY"] = 1
    if st.pixel_shader:
        defines["USER_PIXEL_SHADER"] = 1
    if has_vertex_colours(scene) or (shading not in ("gouraud", "flat")
                                     and any(o.material.texture is not None
                                             for o in scene.objects)):
        defines["VERTEX_TINT"] = 1  # vertex colours or base-colour texels tint materials
    return defines, lights


def has_vertex_colours(scene) -> bool:
    """Whether any object's mesh has vertex colours (which tint its material)."""
    return any(o.mesh.colors is not None for o in scene.objects)


def describe_lighting(defines: dict, lights: list, shading: str) -> str:
    """The specialisation in words, for --explain."""
    names = [n for bit, n in ((TERM_AMBIENT, "ambient"), (TERM_DIFFUSE, "diffuse"),
                              (TERM_SPECULAR, "specular")) if defines["TERMS"] & bit]
    kinds = ", ".join(lt.type for lt in lights) or "none"
    text = (f"{shading}; {defines['NUM_LIGHTS']} light(s): {kinds}; "
            f"terms: {'+'.join(names) or 'none'}")
    if "SHADOW_MASK" in defines:
        kind = {v: k for k, v in SHADOW_FILTER.items()}
        f = ShadowFilter(kind[defines["SHADOW_FILTER"]], defines["SHADOW_TAPS"])
        text += f"; shadows {f} (mask {defines['SHADOW_MASK']})"
    return text


def shading_reads(defines: dict) -> tuple[str, ...]:
    """The shadow maps a shading pass with ``defines`` reads (none without a mask)."""
    return ("shadow_atlas",) if "SHADOW_MASK" in defines else ()


def shading_args(fc) -> tuple:
    """(materials, lights, ambient, shadow faces, shadow atlas): the arguments every
    shading kernel takes, the constants staged once a frame (prepare_shading)."""
    _, atlas = fc.shared["shadow_buffers"]  # (the faces by name: flushed, they are a view)
    return (fc.buf("materials"), fc.buf("lights"), float4(fc.scene.ambient),
            fc.buf("shadow_faces"), atlas)


def prepare_shading(fc, atlas_layout) -> None:
    """Stage the lights (in eye space, with their shadow faces) and the materials, once a
    frame; ``atlas_layout(fc)`` gives the lights' face ranges and the shadow buffers."""
    if "shadow_buffers" in fc.shared:
        return
    info, buffers = atlas_layout(fc)
    fc.shared["shadow_buffers"] = buffers
    fc.stage("lights", structs.pack_lights(active_lights(fc.scene), fc.view, info))
    mats = structs.pack_materials([o.material for o in fc.scene.objects])
    fc.stage("materials", structs.pack_receive(mats, [o.receive_shadows
                                                      for o in fc.scene.objects]))


@dataclass(eq=False)
class ShadingPass(Pass):
    """A pass that evaluates the lighting equation: it stages the lights and materials (and
    the shadow atlas's layout, from ``atlas_layout``) before the frame's first kernel."""

    atlas_layout: object = None

    def prepare(self, fc) -> None:
        prepare_shading(fc, self.atlas_layout)


@dataclass(eq=False)
class LightPass(ShadingPass):
    """Gouraud (per vertex) or flat (per face) lighting into 'vcolor'."""

    mode: str = "gouraud"

    def encode(self, fc) -> None:
        args = shading_args(fc)
        ins = shader_inserts(fc.settings, "pixel_shader")
        tint = "VERTEX_TINT" in self.defines  # the kernel reads the colours from out first
        if self.mode == "gouraud":
            if fc.nv:
                out = fc.buf("vcolor", 16 * fc.nv)
                if tint:
                    fc.copy(out, fc.buf("vertex_colors"), 16 * fc.nv)
                fc.launch_items("shade.cl", "light_vertices", fc.nv, fc.buf("eye_pos"),
                                fc.buf("eye_nrm"), fc.buf("vertex_obj"), *args, np.uint32(fc.nv),
                                out, defines=self.defines, inserts=ins)
        elif fc.nt:
            out = fc.buf("vcolor", 16 * fc.nt)
            if tint:
                fc.copy(out, fc.buf("face_colors"), 16 * fc.nt)
            fc.launch_items("shade.cl", "light_faces", fc.nt, fc.buf("tris"),
                            fc.buf("eye_pos"), *args, np.uint32(fc.nt), out, defines=self.defines,
                            inserts=ins)


def light_pass(mode: str, defines: dict, text: str, atlas_layout) -> LightPass:
    tint = "VERTEX_TINT" in defines
    if mode == "gouraud":
        entry, reads, what = "light_vertices", ("eye_pos", "eye_nrm", "vertex_obj"), "per vertex"
        reads += ("vertex_colors",) if tint else ()
    else:
        entry, reads, what = "light_faces", ("tris", "eye_pos"), "per face"
        reads += ("face_colors",) if tint else ()
    return LightPass("light", "shade.cl", (entry,), f"{what}; {text}", defines,
                     reads=reads + shading_reads(defines), writes=("vcolor",),
                     uploads=SHADING_UPLOADS, mode=mode, atlas_layout=atlas_layout)
