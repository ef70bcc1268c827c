"""The one function that builds a frame's plan from the scene, the settings and what the
caller asks for.  ``--explain``, ``Renderer.plan()`` and the executor all use its list.

Candidates are added for everything the scene could call for (a shadow pass per light with
``shadows = true``, velocities wherever something moves); ``cull`` then drops every pass whose
writes nobody reads (no receiver, no velocity blur, no velocity asked for); where nothing
reads the G-buffer, G-buffer, shading and resolve fuse into one kernel (shade_visible); where
a blur runs at a sample a pixel for the 8-bit image alone, the resolve fuses into it
(motion.passes.fuse_resolve).
"""

from __future__ import annotations

from .frame.graph import Pass, check_order, cull, head_groups
from .frame.resources import INPUTS, OUTPUTS
from .motion.passes import blur_passes, fuse_resolve, velocity_pass
from .motion.plan import MotionPlan
from .motion.reference import average_pass
from .passes.gbuffer import gbuffer_pass
from .passes.lighting import (
    describe_lighting,
    has_vertex_colours,
    light_pass,
    lighting_defines,
)
from .passes.raster import raster_passes
from .passes.resolve import resolve_pass
from .passes.shade import shade_pass, shade_visible_pass
from .passes.texture import has_surface_maps, is_textured, texture_pass
from .passes.vertex import vertex_pass
from .shadows.passes import shading_layout, shadow_passes

PER_VERTEX = ("gouraud", "flat")


def build_plan(scene, settings, motion: MotionPlan, profile,
               outputs: frozenset = frozenset({"image"})) -> list[Pass]:
    """The passes a frame of ``scene`` runs, in order, for ``outputs`` (names of
    clshade.frame.resources.OUTPUTS) on a renderer with ``profile``."""
    st, mp, shading = settings, motion, settings.shading
    defines, lights = lighting_defines(scene, shading, st)
    lit = describe_lighting(defines, lights, shading)
    if st.pixel_shader:
        from pathlib import Path

        lit = f"pixel shader {Path(st.pixel_shader).name} with " + lit
    passes: list[Pass] = [vertex_pass(scene, st)]
    passes += raster_passes(scene, st, profile)
    passes += shadow_passes(scene, st, profile)
    if shading in PER_VERTEX:
        passes.append(light_pass(shading, defines, lit, shading_layout))
    tint = "VERTEX_TINT" in defines
    vertex_tint = has_vertex_colours(scene)
    ahead = prefetch_defines(profile)
    passes.append(gbuffer_pass(shading, vertex_tint and shading not in PER_VERTEX, ahead))
    textured = is_textured(scene)
    maps = textured and has_surface_maps(scene) and shading not in PER_VERTEX
    if textured:  # after the G-buffer's colours (vertex, Gouraud), which the texel multiplies
        passes.append(texture_pass(scene, st, vertex_tint or shading in PER_VERTEX, maps))
    if shading not in PER_VERTEX:
        passes.append(shade_pass(defines, lit, shading_layout, maps, profile.shade_lanes))
    if mp.anything_moves or "velocity" in outputs:
        passes.append(velocity_pass(mp))
    blurred = mp.method in ("velocity", "camera")
    if blurred:
        passes += blur_passes(mp, st)
    passes.append(resolve_pass(st, blurred))
    if mp.method == "reference":
        span = f"exposure [{mp.exposure.start:.4g}, {mp.exposure.end:.4g}] s"
        passes.append(average_pass(st, span))
    wanted = {r for o in outputs for r in OUTPUTS[o]}
    plan = cull(passes, wanted)
    if (profile.direct_shading and outputs - {"shadow_maps"} == {"image"}
            and st.supersample == 1 and shading not in PER_VERTEX and not tint
            and not any(p.name in ("velocity", "blur", "average") for p in plan)):
        plan = _fuse_direct(plan, {**defines, **ahead}, lit, st, profile.shade_lanes)
    if outputs - {"shadow_maps"} == {"image"} and st.supersample == 1 and blurred:
        plan = fuse_resolve(plan, st)
    if profile.early_head:  # the order the executor queues them in
        plan = [p for group in head_groups(plan) for p in group]
    check_order(plan, INPUTS)
    return plan


def prefetch_defines(profile) -> dict:
    """surface.h's PREFETCH_AHEAD for the kernels that read the visibility buffer's surfaces
    (build_gbuffer, shade_visible), where the profile asks the caches ahead."""
    d = profile.prefetch_ahead
    return {"PREFETCH_AHEAD": d} if d else {}


def _fuse_direct(plan: list[Pass], defines: dict, lit: str, st, lanes: int) -> list[Pass]:
    """G-buffer, per-pixel shading and resolve as one kernel: the same bytes, less traffic
    (``lanes``: the profile's shade_lanes)."""
    fused = {"gbuffer", "shade", "resolve"}
    keep = [p for p in plan if p.name not in fused]
    return keep + [shade_visible_pass(defines, lit, st.srgb, shading_layout, lanes)]


def diagram(plan: list[Pass]) -> str:
    """The plan as a Mermaid flowchart: a node per pass (its kernel file), an edge per
    resource from the pass that last wrote it to each pass that reads it."""
    ids = {p.name: f"p{i}" for i, p in enumerate(plan)}
    lines = ["flowchart TD"]
    inputs = sorted({r for p in plan for r in p.reads if r in INPUTS})
    if inputs:
        lines.append(f'  in(["meshes: {", ".join(inputs)}"])')
    for p in plan:
        lines.append(f'  {ids[p.name]}["{p.name}<br/><small>{p.kernel}</small>"]')
    writer: dict[str, str] = dict.fromkeys(INPUTS, "in")
    for p in plan:
        edges: dict[str, list[str]] = {}
        for r in p.reads:
            if r in writer:
                edges.setdefault(writer[r], []).append(r)
        for src, names in edges.items():
            lines.append(f'  {src} -->|"{", ".join(names)}"| {ids[p.name]}')
        for r in p.writes:
            writer[r] = ids[p.name]
    return "\n".join(lines)


def describe(plan: list[Pass]) -> str:
    """The plan as --explain prints it, without the times."""
    return "\n".join(str(p).split(" ms  ", 1)[-1].join((f"{p.name:<10} ", ""))
                     for p in plan)

