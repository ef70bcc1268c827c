"""clshade's kernels for other pipelines: build them in your own pyopencl context, and pack
the structs they exchange (kernels/clshade.h, mirrored by the numpy dtypes below).

    import pyopencl as cl, clshade.kernels as K
    ctx = cl.create_some_context()
    prg = K.build(ctx, "motion.cl")                       # a pyopencl.Program
    blur = cl.Kernel(prg, "camera_blur")                  # arguments: docs/kernels.md
    lights = K.pack_lights(scene.lights, view)            # Light[] in eye space

Each kernel file's header comment documents its kernels, buffers (element type, layout,
units, spaces) and defines; ``python -m clshade.kernels --reference`` prints them as the
reference page (docs/kernels.md, which a test keeps current).  The layouts are versioned:
ABI_VERSION (CLSHADE_ABI_VERSION in clshade.h) rises whenever one changes; CHANGELOG.md says
how.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

from .paths import kernel_dir
from .programs import assemble
from .programs import build as _build
from .structs import (
    ABI_VERSION,
    LIGHT,
    MATERIAL,
    OBJECT_MOTION,
    OBJECT_XFORM,
    SHADOW_FACE,
    TRI_SETUP,
    pack_lights,
    pack_materials,
)

__all__ = ["ABI_VERSION", "LIGHT", "MATERIAL", "OBJECT_MOTION", "OBJECT_XFORM", "SHADOW_FACE",
           "TRI_SETUP", "build", "entry_points", "files", "lighting_defines", "mat4",
           "pack_lights", "pack_materials", "pack_shadows", "reference", "reprojection",
           "source"]

#: the struct of clshade.h each dtype mirrors
STRUCTS = {"Light": LIGHT, "Material": MATERIAL, "ObjectXform": OBJECT_XFORM,
           "ObjectMotion": OBJECT_MOTION, "ShadowFace": SHADOW_FACE, "TriSetup": TRI_SETUP}


def files() -> list[str]:
    """The kernel sources and headers, by name (``vertex.cl``, ``clshade.h``, ...)."""
    d = kernel_dir()
    return sorted(p.name for p in d.iterdir() if p.suffix in (".cl", ".h"))


def source(name: str) -> str:
    """kernels/``name`` with its includes inlined (what build() compiles)."""
    return assemble(name)


def build(ctx, name: str, defines: dict | None = None):
    """Build kernels/``name`` for ``ctx``'s devices with ``-D`` ``defines``; returns a
    pyopencl.Program.  A build error raises clshade.KernelBuildError naming file and line."""
    return _build(ctx, name, defines)


def entry_points(name: str) -> list[str]:
    """The ``__kernel`` functions defined in kernels/``name``."""
    return re.findall(r"__kernel\s+void\s+(\w+)", (kernel_dir() / name).read_text())


def mat4(*matrices) -> np.ndarray:
    """Row-major 4x4 matrices as float32[n, 16]: the layout of ``Mat4`` (clshade.h), for a
    ``__global const Mat4 *`` argument."""
    return np.stack([np.asarray(m, np.float64).reshape(16) for m in matrices]).astype(np.float32)


def reprojection(frame_camera, start_camera, end_camera, aspect: float) -> np.ndarray:
    """Mat4[2] for camera_blur and build_velocity: the frame's clip space to clip space at the
    start and at the end of the exposure (the thesis's M_prev * M^-1), composed in float64."""
    vp = frame_camera.projection(aspect) @ frame_camera.view()
    inv = np.linalg.inv(vp)
    return mat4(start_camera.projection(aspect) @ start_camera.view() @ inv,
                end_camera.projection(aspect) @ end_camera.view() @ inv)


def lighting_defines(scene, shading: str = "phong", settings=None) -> dict:
    """The defines clshade builds shade.cl with for ``scene`` (light count and kinds, terms,
    shadow filter): pass them to build() to run shade_pixels as clshade does."""
    from .stages import lighting_defines as _defines

    return _defines(scene, shading, settings)[0]


def pack_shadows(scene, shadow_maps, view: np.ndarray):
    """Everything shade_pixels needs for shadows, from ``Renderer.shadow_maps(scene)``:
    (lights, faces, atlas) — Light[] in eye space with their face ranges, ShadowFace[], and
    the maps' depths laid out face after face (float32)."""
    from .stages import active_lights
    from .structs import pack_shadow_faces, shadow_size_term

    lights = active_lights(scene)
    recs, spans = pack_shadow_faces([m.faces for m in shadow_maps], np.linalg.inv(view))
    info = {m.light: (first, count, shadow_size_term(lights[m.light]))
            for m, (first, count, _) in zip(shadow_maps, spans, strict=True)}
    atlas = (np.concatenate([m.depth.reshape(-1) for m in shadow_maps]).astype(np.float32)
             if shadow_maps else np.zeros(4, np.float32))
    return pack_lights(lights, view, info), recs, atlas


def _header(path: Path) -> str:
    text = path.read_text()
    m = re.match(r"\s*/\*(.*?)\*/", text, re.S)
    if not m:
        return ""
    lines = [re.sub(r"^ ?\* ?", "", ln) for ln in m.group(1).splitlines()]
    return "\n".join(lines).strip("\n")


def reference() -> str:
    """The kernel reference page: every file's header comment and the struct layouts."""
    out = ["# Kernel reference", "",
           "Generated by `python -m clshade.kernels --reference` from the header comment of each",
           "file in `kernels/` (a test checks it is current). Build a kernel into your own",
           "pyopencl context with `clshade.kernels.build(ctx, NAME, defines)`; the structs are",
           f"in `clshade.h`, mirrored by numpy dtypes in `clshade.kernels`. Kernel ABI version "
           f"{ABI_VERSION} (`CLSHADE_ABI_VERSION`; see CHANGELOG.md).", "",
           "## Structs (clshade.h)", "",
           "| struct | bytes | fields (byte offset) |", "|---|---|---|"]
    for name, dt in STRUCTS.items():
        fields = ", ".join(f"`{f}` {dt.fields[f][0].base.name}[{dt.fields[f][0].shape[0]}] "
                           f"({dt.fields[f][1]})" for f in dt.names)
        out.append(f"| `{name}` | {dt.itemsize} | {fields} |")
    out.append("")
    d = kernel_dir()
    for name in ["clshade.h"] + [f for f in files() if f != "clshade.h"]:
        kinds = entry_points(name) if name.endswith(".cl") else []
        out += [f"## {name}" + (f" — {', '.join(f'`{k}`' for k in kinds)}" if kinds else ""),
                "", "```", _header(d / name), "```", ""]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args[:1] != ["--reference"]:
        print("usage: python -m clshade.kernels --reference [--check FILE]", file=sys.stderr)
        return 2
    text = reference()
    if args[1:2] == ["--check"]:
        current = Path(args[2]).read_text() if Path(args[2]).is_file() else ""
        if current != text + "\n":
            print(f"{args[2]} is out of date: python -m clshade.kernels --reference > {args[2]}",
                  file=sys.stderr)
            return 1
        return 0
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
