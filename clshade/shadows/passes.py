"""The shadow passes: each shadow-casting light's depth map(s), rendered by the same
Rasterizer in its depth-only mode, into one atlas that the shading kernels read.

The atlas's layout (every face's frustum and place) is made once a frame, for all shadow
passes and for the lights that point at their faces (``atlas_layout``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DeviceError
from ..frame.graph import Pass
from ..gpu import structs
from ..passes.common import shader_inserts
from ..passes.raster import slot_note
from ..passes.texture import MASK_READS, has_alpha_masks, mask_buffers, stage_object_maps
from ..passes.vertex import object_xforms, vertex_defines
from ..raster.clipfree import pass_clip_runs
from ..raster.rasterizer import (
    SMALL_DEPTH_ENTRIES,
    SMALL_ENTRIES,
    Rasterizer,
    RasterJob,
    path_note,
    setup_entries,
    small_class,
)
from ..raster.scan import SCAN_ENTRIES
from ..scene.lights import active_lights
from .filters import filter_of
from .frusta import SceneBoxes, light_faces


@dataclass(eq=False)
class ShadowPass(Pass):
    """Light ``light``'s map(s): its faces' vertices transformed, rasterised into the atlas."""

    def prepare(self, fc) -> None:
        layout = atlas_layout(fc)
        fc.raster_passes += sum(1 for s, _, _ in layout.faces if s is self)
        if "fine_raster_masked" in self.entry:
            stage_object_maps(fc)

    def encode(self, fc) -> None:
        layout, pool, nv = fc.shared["shadow_layout"], fc.pool, fc.nv
        atlas = fc.buf("shadow_atlas")
        # (clip-space positions alone: vertex.cl's CLIP_ONLY, whose eye-space outputs are
        # unused, so they get a token buffer)
        sm_clip, unused = pool.get("sm_clip", 16 * nv), pool.get("sm_unused", 16)
        vdefs = {**vertex_defines(fc.settings), "CLIP_ONLY": 1}
        in_place = fc.profile.atlas_views
        alpha = mask_buffers(fc)  # (one scan of the materials for all the light's faces)
        ntris = fc.ncasters if nv else 0
        for j, (s, f, off) in enumerate(layout.faces):
            if s is not self:
                continue
            if nv and fc.ncasters:
                fc.launch_items("vertex.cl", "transform_vertices", nv, fc.buf("positions"),
                                fc.buf("normals"), fc.buf("vertex_obj"), pool[f"sm_xforms{j}"],
                                pool[f"sm_projection{j}"], unused, unused, sm_clip,
                                np.uint32(nv), fc.t_now, defines=vdefs,
                                inserts=shader_inserts(fc.settings, "vertex_shader"))
            npix = f.width * f.height
            job = RasterJob(sm_clip, fc.buf("caster_tris"), "caster_tris", ntris, f.width,
                            f.height, "none", fc.profile.shadow_tile_size, depth_only=True,
                            depth_out=atlas if in_place else None,
                            depth_base=off if in_place else 0, alpha=alpha,
                            small=small_class(fc.profile, ntris, npix, alpha is not None))
            job.clip_runs = pass_clip_runs(fc, f.view, f.proj, ntris, casters=True)
            fc.rasterizer.draw(fc, job)
            if not in_place:  # rendered into a map of its own, then copied there
                fc.launch("raster.cl", "place_map", (npix,), None, pool["sm_vis_depth"], atlas,
                          np.uint32(off), np.uint32(npix))


@dataclass
class AtlasLayout:
    """The frame's shadow faces: per light (index among active lights) its first face,
    face count and PCSS size term; every face as (pass, ShadowFace, first texel)."""

    info: dict
    faces: list
    buffers: tuple  # (None: 'shadow_faces' is asked for by name once flushed), 'shadow_atlas'


def atlas_layout(fc) -> AtlasLayout:
    """The frame's atlas layout, made once: faces fitted and packed, their records and
    per-face transforms staged, the atlas allocated."""
    return fc.once("shadow_layout", lambda: _layout(fc))


def _layout(fc) -> AtlasLayout:
    passes = [p for p in fc.plan if isinstance(p, ShadowPass)]
    pool, scene, st = fc.pool, fc.scene, fc.settings
    if not passes:
        return AtlasLayout({}, [], (pool.get("shadow_faces", 16), pool.get("shadow_atlas", 16)))
    lights = active_lights(scene)
    reach = filter_of(st.shadow_filter).reach(st.shadow_radius)
    aspect = st.width / st.height
    boxes = SceneBoxes.of(scene.objects)  # once for all the lights
    face_lists = [light_faces(scene, lights[s.light],
                              lights[s.light].shadow_map_size or st.shadow_map_size,
                              reach, aspect, boxes) for s in passes]
    rec, spans = structs.pack_shadow_faces(face_lists, np.linalg.inv(fc.view))
    faces, info = [], {}
    for s, fl, (first, count, off) in zip(passes, face_lists, spans, strict=True):
        info[s.light] = (first, count, structs.shadow_size_term(lights[s.light]))
        for f in fl:
            faces.append((s, f, off))
            off += f.width * f.height
    texels = sum(f.width * f.height for fl in face_lists for f in fl)
    fc.stage("shadow_faces", rec)
    if texels * 4 > fc.memory_budget:
        raise DeviceError(f"shadow maps need {texels * 4 / 2**20:.0f} MiB, more than this "
                          f"device's budget of {fc.memory_budget / 2**20:.0f} MiB")
    atlas = pool.get("shadow_atlas", 4 * texels)
    models = fc.model_matrices()
    for j, (_, f, _) in enumerate(faces):
        fc.stage(f"sm_xforms{j}", object_xforms(scene, f.view, normals=False, models=models))
        fc.stage(f"sm_projection{j}", structs.mat4(f.proj))
    return AtlasLayout(info, faces, (None, atlas))


def shading_layout(fc):
    """For the shading passes: the lights' face ranges and the shadow buffers."""
    layout = atlas_layout(fc)
    return layout.info, layout.buffers


def shadow_passes(scene, settings, profile=None) -> list[ShadowPass]:
    """A pass per emitting light with ``shadows = true`` (culled where nothing reads its
    map: no object receives shadows)."""
    out = []
    masked = has_alpha_masks(scene)
    casters = sum(o.mesh.triangle_count for o in scene.objects if o.cast_shadows)
    for i, lt in enumerate(active_lights(scene)):
        if not lt.shadows:
            continue
        size = lt.shadow_map_size or settings.shadow_map_size
        shape = {"directional": "orthographic, fitted to the view",
                 "point": "cube of 6 faces"}.get(lt.type, "perspective")
        if lt.type == "spot" and lt.outer_cone > 60.0:
            shape = "cube of 6 faces (cone wider than 60 degrees)"
        out.append(ShadowPass(
            f"shadow[{i}]", "vertex.cl+setup.cl+raster.cl",
            ("transform_vertices",
             *(setup_entries(profile, casters) if profile is not None
               else ("count_triangles", "setup_triangles")), "clear_counts",
             "bin_count", "bin_write", "fine_raster_masked" if masked else "fine_raster"),
            f"{lt.type} light {i}, {size[0]}x{size[1]}, {shape}"
            + (", alpha masks" if masked else "")
            + (f"; {path_note(profile, casters, size[0] * size[1], masked, True)}"
               + slot_note(profile, casters, settings) if profile is not None else ""),
            {**vertex_defines(settings), "CLIP_ONLY": 1},
            reads=("positions", "normals", "vertex_obj", "caster_tris")
            + (MASK_READS if masked else ()),
            writes=("shadow_atlas",),
            uploads=("shadow_faces",) + (("object_maps",) if masked else ()),
            variants=SCAN_ENTRIES + Rasterizer.VARIANTS + ("place_map",)
            + (SMALL_ENTRIES + SMALL_DEPTH_ENTRIES
               if profile is not None and profile.small_triangles else ()),
            light=i))
    return out
