"""The frame as a list of stages, built from what the scene calls for.

A stage names the kernel it launches and, for specialised kernels, the compile-time defines
the scene chose.  ``plan()`` decides the list without touching a device, so tests and
``clshade render --explain`` can say what will run and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .motion import Exposure
from .scene import RenderSettings, Scene

TERM_AMBIENT, TERM_DIFFUSE, TERM_SPECULAR = 1, 2, 4
MODE_TERMS = {"phong": 7, "blinn": 7, "gouraud": 7, "flat": 7, "shadow": 0,
              "ambient": TERM_AMBIENT, "diffuse": TERM_DIFFUSE, "specular": TERM_SPECULAR}
KIND_CODE = {"directional": 0, "point": 1, "spot": 2}


@dataclass
class Stage:
    """One step of a frame: its name, the kernel file and entry points, and what it did."""

    name: str
    kernel: str
    entry: tuple[str, ...]
    detail: str = ""
    defines: dict = field(default_factory=dict)
    ms: float = 0.0
    light: int = -1  # for shadow stages: the light's index among active_lights()

    def __str__(self) -> str:
        d = f"  [{self.detail}]" if self.detail else ""
        return f"{self.name:<10} {self.ms:9.3f} ms  {self.kernel}:{'+'.join(self.entry)}{d}"


def _nonzero(c) -> bool:
    return any(x > 0.0 for x in c)


def active_lights(scene: Scene) -> list:
    """Lights that can contribute anything (a light with all-zero colours is skipped)."""
    return [lt for lt in scene.lights
            if _nonzero(lt.ambient) or _nonzero(lt.diffuse) or _nonzero(lt.specular)]


def shadow_lights(scene: Scene) -> list[int]:
    """Indices (into active_lights) of the lights that cast shadows onto something."""
    if not any(o.receive_shadows for o in scene.objects):
        return []
    return [i for i, lt in enumerate(active_lights(scene)) if lt.shadows]


def lighting_defines(scene: Scene, shading: str, settings: RenderSettings | None = None
                     ) -> tuple[dict, list]:
    """Compile-time specialisation of lighting.h for this scene and mode."""
    lights = active_lights(scene)
    mats = [o.material for o in scene.objects]
    terms = MODE_TERMS[shading]
    if not (any(_nonzero(m.emission) for m in mats)
            or (any(_nonzero(m.ambient) for m in mats)
                and (_nonzero(scene.ambient) or any(_nonzero(lt.ambient) for lt in lights)))):
        terms &= ~TERM_AMBIENT
    if not (any(_nonzero(m.diffuse) for m in mats) and any(_nonzero(lt.diffuse) for lt in lights)):
        terms &= ~TERM_DIFFUSE
    if not (any(_nonzero(m.specular) for m in mats)
            and any(_nonzero(lt.specular) for lt in lights)):
        terms &= ~TERM_SPECULAR
    kinds = 0
    for i, lt in enumerate(lights):
        kinds |= KIND_CODE[lt.type] << (2 * i)
    defines = {"NUM_LIGHTS": len(lights), "LIGHT_KINDS": f"{kinds:#x}UL", "TERMS": terms,
               "SPECULAR_MODEL": 1 if shading == "blinn" else 0}
    mask = sum(1 << i for i in shadow_lights(scene))
    if mask:
        from .shadows import filter_of

        f = filter_of((settings or scene.render).shadow_filter)
        defines.update(SHADOW_MASK=f"{mask:#x}UL", SHADOW_FILTER=f.code, SHADOW_TAPS=f.taps)
        if f.kind == "disk":
            defines["SHADOW_RADIUS"] = f"{(settings or scene.render).shadow_radius!r}f"
    if shading == "shadow":
        defines["SHADOW_ONLY"] = 1
    if (settings or scene.render).pixel_shader:
        defines["USER_PIXEL_SHADER"] = 1
    return defines, lights


@dataclass(frozen=True)
class MotionPlan:
    """What a frame does about motion: which blur method (None: none), whether the velocity
    stage runs, and the time the frame's geometry is rendered at."""

    method: str | None
    velocity: bool
    render_time: float
    exposure: Exposure
    camera_moves: bool = False
    moving: tuple[int, ...] = ()
    #: the scene at the exposure's start and end (None when nothing is animated)
    start_scene: Scene | None = field(default=None, repr=False, compare=False)
    end_scene: Scene | None = field(default=None, repr=False, compare=False)

    @property
    def anything_moves(self) -> bool:
        return self.camera_moves or bool(self.moving)


def _differs(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.abs(a - b).max() > 1e-12)  # np.allclose(rtol=0), at a tenth of its cost


def motion_plan(scene: Scene, settings: RenderSettings, want_velocity: bool = False
                ) -> MotionPlan:
    """Decide how a frame treats motion: blur only where something moves while the shutter is
    open and samples were asked for; the velocity stage only for the velocity method or when
    velocities are asked for."""
    ex = settings.exposure
    camera_moves, moving = False, ()
    a = b = None
    if scene.animated and ex.length > 0.0:
        a, b = scene.at(ex.start), scene.at(ex.end)
        camera_moves = _differs(a.camera.view(), b.camera.view())
        moving = tuple(i for i, (oa, ob) in enumerate(zip(a.objects, b.objects, strict=True))
                       if _differs(oa.model_matrix(), ob.model_matrix()))
    method = None
    if settings.motion_blur > 0 and (camera_moves or moving):
        method = settings.motion_blur_method
        if method == "auto":
            method = "velocity" if moving else "camera"
    # the image-space methods render the middle of the exposure and blur both ways from it
    render_time = ex.mid if method in ("velocity", "camera") else settings.time
    if method == "camera" and not camera_moves:
        method = None  # the thesis's method sees only the camera: nothing to blur
    return MotionPlan(method, method == "velocity" or want_velocity, render_time, ex,
                      camera_moves, moving, a, b)


def blur_tile(w: int, h: int) -> int:
    """The reconstruction filter's tile size K in samples: the longest blur radius, so a
    blur is at most 2K long (1/16 of the larger side of the sample grid, 8 .. 64)."""
    return int(min(64, max(8, -(-max(w, h) // 32))))


def _describe_lighting(defines: dict, lights: list, shading: str) -> str:
    names = [n for bit, n in ((1, "ambient"), (2, "diffuse"), (4, "specular"))
             if defines["TERMS"] & bit]
    kinds = ", ".join(lt.type for lt in lights) or "none"
    text = (f"{shading}; {defines['NUM_LIGHTS']} light(s): {kinds}; "
            f"terms: {'+'.join(names) or 'none'}")
    if "SHADOW_MASK" in defines:
        from .shadows import FILTER_CODES, ShadowFilter

        kind = {v: k for k, v in FILTER_CODES.items()}
        f = ShadowFilter(kind[defines["SHADOW_FILTER"]], defines["SHADOW_TAPS"])
        text += f"; shadows {f} (mask {defines['SHADOW_MASK']})"
    return text


def shades_directly(settings: RenderSettings, mp: MotionPlan) -> bool:
    """Whether a frame can light its pixels straight from the visibility buffer
    (shade.cl's shade_visible) instead of through a G-buffer: one sample a pixel, per-pixel
    shading, no motion blur or velocity (they read the G-buffer).  The caller adds that
    nothing else wants the G-buffer or the float image."""
    return (settings.supersample == 1 and settings.shading not in ("gouraud", "flat")
            and mp.method is None and not mp.velocity)


def plan(scene: Scene, settings: RenderSettings, motion: MotionPlan | None = None,
         direct: bool = False) -> list[Stage]:
    """The stages a frame of ``scene`` runs with ``settings`` (and ``motion``, by default
    what motion_plan() decides).  ``direct``: shade from the visibility buffer in one
    kernel, G-buffer and resolve included, where shades_directly() allows."""
    mp = motion or motion_plan(scene, settings)
    direct = direct and shades_directly(settings, mp)
    ss = settings.supersample
    w, h = settings.width * ss, settings.height * ss
    tris = sum(o.mesh.triangle_count for o in scene.objects)
    verts = sum(len(o.mesh.positions) for o in scene.objects)
    vs = settings.vertex_shader
    stages = [Stage("vertex", "vertex.cl", ("transform_vertices",), f"{verts} vertices"
                    + (f"; vertex shader {Path(vs).name}" if vs else ""),
                    {"USER_VERTEX_SHADER": 1} if vs else {})]
    shading = settings.shading
    defines, lights = lighting_defines(scene, shading, settings)
    lit = _describe_lighting(defines, lights, shading)
    if settings.pixel_shader:
        lit = f"pixel shader {Path(settings.pixel_shader).name} with " + lit
    for i in shadow_lights(scene):
        lt = lights[i]
        size = lt.shadow_map_size or settings.shadow_map_size
        shape = {"directional": "orthographic, fitted to the view",
                 "point": "cube of 6 faces"}.get(lt.type, "perspective")
        if lt.type == "spot" and lt.outer_cone > 60.0:
            shape = "cube of 6 faces (cone wider than 60 degrees)"
        stages.append(Stage(f"shadow[{i}]", "vertex.cl+setup.cl+raster.cl",
                            ("transform_vertices", "setup", "bin", "fine_raster"),
                            f"{lt.type} light {i}, {size[0]}x{size[1]}, {shape}", light=i))
    if shading == "gouraud":
        stages.append(Stage("light", "shade.cl", ("light_vertices",), "per vertex; " + lit,
                            defines))
    elif shading == "flat":
        stages.append(Stage("light", "shade.cl", ("light_faces",), "per face; " + lit, defines))
    stages += [
        Stage("setup", "setup.cl", ("count_triangles", "scan", "setup_triangles"),
              f"{tris} triangles, cull {settings.cull}"),
        Stage("bin", "raster.cl", ("bin_count", "scan", "bin_write"),
              f"{-(-w // 8)}x{-(-h // 8)} tiles of 8x8"),
        Stage("raster", "raster.cl", ("fine_raster",), f"{w}x{h} samples"),
    ]
    if direct:
        return stages + [Stage("shade", "shade.cl", ("shade_visible",),
                               "per pixel, from the visibility buffer (no G-buffer), "
                               f"{'sRGB' if settings.srgb else 'linear'} 8-bit output; " + lit,
                               defines)]
    stages.append(Stage("gbuffer", "gbuffer.cl", ("build_gbuffer",),
                        "depth, normal, eye position"))
    if shading not in ("gouraud", "flat"):
        stages.append(Stage("shade", "shade.cl", ("shade_pixels",), "per pixel; " + lit,
                            defines))
    ex = mp.exposure
    span = f"exposure [{ex.start:.4g}, {ex.end:.4g}] s"
    if mp.method == "reference":
        stages.append(Stage("average", "host", ("mean",),
                            f"{settings.motion_blur} sub-frames over the {span}"))
        return stages + [_resolve_stage(settings)]
    if mp.velocity:
        what = [f"{len(mp.moving)} moving object(s)"] + (["camera"] if mp.camera_moves else [])
        stages.append(Stage("velocity", "velocity.cl", ("motion_vertices", "build_velocity"),
                            f"{', '.join(what)}; {span}"))
    if mp.method == "velocity":
        k = blur_tile(w, h)
        stages.append(Stage("tiles", "motion.cl", ("tile_max_rows", "tile_max", "neighbor_max"),
                            f"{-(-w // k)}x{-(-h // k)} tiles of {k}x{k}"))
        stages.append(Stage("blur", "motion.cl", ("pack_samples", "reconstruct"),
                            f"tile-max reconstruction (McGuire 2012), coverage-weighted, "
                            f"{settings.motion_blur} taps, "
                            f"rendered at t = {mp.render_time:.4g} s"))
    elif mp.method == "camera":
        stages.append(Stage("blur", "motion.cl", ("camera_blur",),
                            f"the thesis: depth reprojected with the camera's matrices, "
                            f"{settings.motion_blur} taps, rendered at t = "
                            f"{mp.render_time:.4g} s"))
    return stages + [_resolve_stage(settings)]


def _resolve_stage(settings: RenderSettings) -> Stage:
    ss = settings.supersample
    return Stage("resolve", "resolve.cl", ("resolve",),
                 f"{ss}x{ss} supersampling, {'sRGB' if settings.srgb else 'linear'}")
