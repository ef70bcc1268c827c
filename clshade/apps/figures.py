"""The thesis's result figures and clshade's own, regenerated side by side with labels.

``clshade figures [--out DIR] [--size WxH] [--only NAME ...]`` writes one PNG per figure.  Each
figure is a function returning its panels, (label, linear float image) pairs, rendered from
the scenes in ``scenes/`` with one setting changed per panel, so a figure shows what that
setting does and nothing else.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..paths import scene_dir
from ..renderer import Renderer
from ..scene.loader import load_scene
from ..scene.model import Scene
from .output import Progress, save_atomic

Panel = tuple[str, np.ndarray]


@dataclass(frozen=True)
class Figure:
    name: str  # file stem: fig10-components
    caption: str
    scene: str  # the scene file in scenes/ that reproduces it
    panels: Callable[[Renderer, Scene, dict], list[Panel]] | None = None
    #: a figure drawn from data rather than rendered: returns the whole 8-bit sheet, or None
    #: where its data is missing (then the figure is skipped)
    sheet: Callable[[], np.ndarray | None] | None = None


def _lights(scene: Scene, **changes) -> Scene:
    return dataclasses.replace(scene, lights=[dataclasses.replace(lt, **changes)
                                              for lt in scene.lights])


def _shadowed(scene: Scene, indices: Iterable[int]) -> Scene:
    keep = set(indices)
    return dataclasses.replace(scene, lights=[dataclasses.replace(lt, shadows=i in keep)
                                              for i, lt in enumerate(scene.lights)])


# ------------------------------------------------------------------ Phong (thesis ch. 2)

def _components(r, s, kw):
    return [(m, r.render_float(s, shading=m, **kw)) for m in ("ambient", "diffuse", "specular")]


def _depth(r, s, kw):
    kw = dict(kw, supersample=1)  # the buffers are per sample; show them at panel size
    g = r.gbuffer(s, **kw)
    # clshade stores reversed Z (near 1, far 0); OpenGL's depth buffer holds 1 - that
    gl_depth = 1.0 - np.where(np.isfinite(g.depth), g.depth, 0.0)
    z = -g.position[..., 2]
    hit = g.object >= 0
    lin = np.zeros_like(z)
    if hit.any():
        lo, hi = z[hit].min(), z[hit].max()
        lin[hit] = 1.0 - (z[hit] - lo) / max(hi - lo, 1e-6)
    grey = lambda a: np.repeat(a[..., None], 3, -1).astype(np.float32)  # noqa: E731
    return [("colour", r.render_float(s, **kw)),
            ("depth buffer, OpenGL's convention", grey(gl_depth)),
            ("eye depth, near = white", grey(lin))]


def _light_count(r, s, kw):
    one = dataclasses.replace(s, lights=s.lights[:1])
    return [("one light", r.render_float(one, **kw)),
            (f"{len(s.lights)} lights", r.render_float(s, **kw))]


def _light_types(r, s, kw):
    spot = next(lt for lt in s.lights if lt.type == "spot")
    sun = dataclasses.replace(spot, type="directional", diffuse=(0.8, 0.78, 0.72),
                              direction=tuple(-np.asarray(spot.position)
                                              / np.linalg.norm(spot.position)))
    return [("directional", r.render_float(dataclasses.replace(s, lights=[sun]), **kw)),
            ("spot (inner and outer cone)",
             r.render_float(dataclasses.replace(s, lights=[spot]), **kw))]


def _shading_models(r, s, kw):
    s = _shadowed(s, [])  # per-vertex and per-face modes would sample shadows there too
    return [(m, r.render_float(s, shading=m, **kw)) for m in ("flat", "gouraud", "phong")]


# ------------------------------------------------------------------ shadows (thesis ch. 4)

def _acne(r, s, kw):
    bare = _lights(s, shadow_bias=0.0, shadow_slope_bias=0.0, shadow_normal_offset=0.0)
    return [("no offset: acne", r.render_float(bare, shadow_filter="hard", **kw)),
            ("slope-scaled bias + normal offset (defaults)",
             r.render_float(s, shadow_filter="hard", **kw))]


def _map_size(r, s, kw):
    return [(f"shadow map {w}x{h}", r.render_float(s, shadow_filter="hard",
                                                   shadow_map_size=(w, h), **kw))
            for w, h in ((160, 120), (1280, 960))]


def _pcf(r, s, kw):
    return [(f"PCF {k * k} ({k}x{k})", r.render_float(s, shadow_filter=f"pcf:{k}",
                                                     shadow_map_size=256, **kw))
            for k in (2, 4, 8)]


def _shadows_alone(r, s, kw):
    return [("shadows alone", r.render_float(s, shading="shadow", **kw)),
            ("shadows with Phong lighting", r.render_float(s, **kw))]


def _filters(r, s, kw):
    return [(label, r.render_float(s, shadow_filter=f, **kw))
            for label, f in (("hard", "hard"), ("PCF 4x4", "pcf:4"), ("Vogel disk, 32 taps",
                                                                      "disk:32"),
                             ("PCSS (contact-hardening)", "pcss:32"))]


# ------------------------------------------------------------------ motion blur (thesis ch. 3)

def _blur_samples(r, s, kw):
    # a fast pan (6x the scene's), so that the taps of a short kernel show as copies
    cam = s.camera
    fast = dataclasses.replace(cam.motion, velocity=tuple(6.0 * np.asarray(cam.motion.velocity)))
    s = dataclasses.replace(s, camera=dataclasses.replace(cam, motion=fast))
    return [("no blur" if n == 0 else f"{n} samples",
             r.render_float(s, motion_blur=n, motion_blur_method="camera", **kw))
            for n in (0, 8, 16)]


def _blur_methods(r, s, kw):
    n = s.render.motion_blur or 16
    return [("no blur", r.render_float(s, motion_blur=0, **kw)),
            ("the thesis: camera only", r.render_float(s, motion_blur=n,
                                                       motion_blur_method="camera", **kw)),
            ("per-object velocity (default)", r.render_float(s, motion_blur=n,
                                                             motion_blur_method="velocity",
                                                             **kw)),
            ("reference: 64 sub-frames", r.render_float(s, motion_blur=64,
                                                        motion_blur_method="reference", **kw))]


# ------------------------------------------------------------------ textures

#: the inset of each texture-filter panel: the crop's centre (fractions of the panel) and
#: its side (fraction of the panel's height), magnified 3 times into the top-left corner
INSET_AT, INSET_SIDE, INSET_ZOOM = (0.5, 0.47), 0.14, 3


def _inset(img: np.ndarray) -> np.ndarray:
    """``img`` with a magnified crop (nearest neighbour, so pixels stay pixels) of where the
    floor meets the horizon pasted top left, framed in black."""
    h, w = img.shape[:2]
    side = max(4, int(h * INSET_SIDE))
    cy, cx = int(h * INSET_AT[1]), int(w * INSET_AT[0])
    crop = img[cy - side // 2:cy - side // 2 + side, cx - side // 2:cx - side // 2 + side]
    big = np.repeat(np.repeat(crop, INSET_ZOOM, 0), INSET_ZOOM, 1)
    out = img.copy()
    n = min(big.shape[0], h - 4, w - 4)
    out[: n + 4, : n + 4] = 0.0
    out[2:n + 2, 2:n + 2] = big[:n, :n]
    return out


def _texture_filters(r, s, kw):
    kw = dict(kw, supersample=1)  # filtering is the point: no supersampling to hide it
    return [(label, _inset(r.render_float(s, texture_filter=f, **kw)))
            for label, f in (("nearest (no mip levels)", "nearest"),
                             ("bilinear, nearest level", "bilinear"),
                             ("trilinear (default)", "trilinear"),
                             ("anisotropic, 16 probes", "anisotropic:16"))]


def _assets(r, s, kw):
    return [("still_life.glb as the file has it", r.render_float(s, **kw)),
            ("its materials' textures off", r.render_float(_untextured(s), **kw))]


def _untextured(s: Scene) -> Scene:
    def plain(m):
        return dataclasses.replace(m, texture=None, specular_texture=None,
                                   emission_texture=None, alpha_cutoff=None,
                                   uv_scale=(1.0, 1.0), uv_offset=(0.0, 0.0),
                                   texture_wrap="repeat")
    return dataclasses.replace(s, objects=[dataclasses.replace(o, material=plain(o.material))
                                           for o in s.objects])


# ------------------------------------------------------------------ accuracy against time

def _accuracy_sheet() -> np.ndarray | None:
    """The accuracy-versus-time curves from the kept CPU benchmark results (bench/report.py);
    needs a source checkout, where bench/ is."""
    import importlib.util
    import tempfile

    from PIL import Image

    from ..paths import bench_dir

    bench = bench_dir()
    results = bench / "results" / "cpu-pocl-2core.json" if bench else None
    if results is None or not results.is_file():
        return None
    spec = importlib.util.spec_from_file_location("clshade_bench_report", bench / "report.py")
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    _, curves, _ = report.load(results)
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "curves.png"
        report.picture(curves, out)
        return np.asarray(Image.open(out).convert("RGB"))


FIGURES: dict[str, Figure] = {f.name: f for f in [
    Figure("fig10-components", "Fig. 10: the ambient, diffuse and specular terms alone",
           "demo.toml", _components),
    Figure("fig11-depth", "Fig. 11: the colour and the depth buffer it was rendered with",
           "demo.toml", _depth),
    Figure("fig15-lights", "Fig. 15: one light versus several", "demo.toml", _light_count),
    Figure("fig16-light-types", "Fig. 16: a directional light versus a spot light",
           "demo.toml", _light_types),
    Figure("shading-models", "Flat (per face) versus Gouraud (per vertex) versus Phong "
           "(per pixel)", "demo.toml", _shading_models),
    Figure("fig14-acne", "Fig. 14: shadow acne without a depth offset, and with clshade's "
           "default biases", "shadows.toml", _acne),
    Figure("fig18-map-size", "Fig. 18: shadow-map resolution 160x120 versus 1280x960 "
           "(hard comparisons)", "shadows.toml", _map_size),
    Figure("fig19-pcf", "Fig. 19: PCF with 4, 16 and 64 taps (256x256 map)", "shadows.toml",
           _pcf),
    Figure("fig20-shadows", "Fig. 20: shadows alone, and with Phong lighting from two lights",
           "demo.toml", _shadows_alone),
    Figure("shadow-filters", "Hard versus PCF versus disk versus PCSS shadows",
           "shadows.toml", _filters),
    Figure("fig17-motion-blur", "Fig. 17: the thesis's camera motion blur, a fast pan, with no "
           "blur, 8 and 16 samples", "motion.toml", _blur_samples),
    Figure("blur-methods", "Motion blur: the thesis's method sees the camera only; "
           "per-object velocities blur the ball and cube too", "motion.toml", _blur_methods),
    Figure("texture-filters", "Texture filtering of a floor to the horizon (inset: where it "
           "meets the horizon, 3x)", "textures.toml", _texture_filters),
    Figure("assets", "A glTF file's materials, base-colour textures, vertex colours and alpha "
           "mask (scenes/still_life.toml)", "still_life.toml", _assets),
    Figure("accuracy-vs-time", "Accuracy against time per frame, one curve per technique "
           "(bench/results/cpu-pocl-2core.json)", "", sheet=_accuracy_sheet),
]}


# ------------------------------------------------------------------ composing

def _font(size: int):
    from PIL import ImageFont
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType sizes
        return ImageFont.load_default()


def _font_size(w: int) -> int:
    return max(11, min(18, w // 22))


def panel_boxes(n: int, w: int, h: int, gap: int = 6) -> list[tuple[int, int, int, int]]:
    """Where compose() puts n panels of w x h: (left, top, right, bottom) of each."""
    top = _font_size(w) + 2 * gap
    return [(gap + i * (w + gap), top, gap + i * (w + gap) + w, top + h) for i in range(n)]


def compose(panels: list[Panel], caption: str, gap: int = 6) -> np.ndarray:
    """Panels side by side, each labelled underneath, the caption on top; 8-bit RGB."""
    from PIL import Image, ImageDraw
    h, w = panels[0][1].shape[:2]
    fs = _font_size(w)
    boxes = panel_boxes(len(panels), w, h, gap)
    sheet = Image.new("RGB", (boxes[-1][2] + gap, boxes[0][3] + fs + 2 * gap), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    draw.text((gap, gap), caption, fill=(0, 0, 0), font=_font(fs))
    for (label, img), (x, y, _, bottom) in zip(panels, boxes, strict=True):
        sheet.paste(Image.fromarray(to_8bit(img)), (x, y))
        draw.text((x, bottom + gap), label, fill=(40, 40, 40), font=_font(fs))
    return np.asarray(sheet)


def to_8bit(img: np.ndarray) -> np.ndarray:
    return (np.clip(img, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def make_figures(out: Path, size: tuple[int, int] = (480, 270), only: list[str] | None = None,
                 renderer: Renderer | None = None, progress: bool = True,
                 supersample: int = 2) -> list[Path]:
    """Render the figures named in ``only`` (all by default) into ``out``; returns the files."""
    names = list(FIGURES) if not only else only
    r = renderer or Renderer()
    scenes: dict[str, Scene] = {}
    written = []
    out.mkdir(parents=True, exist_ok=True)
    bar = Progress(len(names), unit="figure", enabled=progress)
    for i, name in enumerate(names, 1):
        fig = FIGURES[name]
        bar.update(i, name)
        if fig.sheet is not None:
            img = fig.sheet()
            if img is None:
                print(f"{name}: skipped (needs a source checkout's bench/results)",
                      file=sys.stderr)
                continue
            path = out / f"{name}.png"
            save_atomic(img, path)
            written.append(path)
            continue
        if fig.scene not in scenes:
            scenes[fig.scene] = load_scene(scene_dir() / fig.scene)
        kw = {"width": size[0], "height": size[1], "supersample": supersample}
        panels = fig.panels(r, scenes[fig.scene], kw)
        path = out / f"{name}.png"
        save_atomic(compose(panels, fig.caption), path)
        written.append(path)
    bar.close()
    return written
