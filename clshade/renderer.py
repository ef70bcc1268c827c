"""The Renderer: clshade's public face over one OpenCL device.

It holds the parts that outlive a frame, each in its own module: the device context and its
kernels (gpu.context), the device-derived knobs (gpu.profile), the named buffers
(gpu.buffers), the meshes on the device (frame.geometry) and the Rasterizer; builds each
frame's plan (pipeline.build_plan) and hands it to the executor
(frame.executor).  Buffers are kept between frames and grown only when a frame needs more.
"""

from __future__ import annotations

import dataclasses
import difflib
from typing import TypedDict, Unpack

import numpy as np

from .errors import SceneError
from .frame.context import Encoder
from .frame.executor import Executor, FrameSpec
from .frame.geometry import Geometry
from .frame.graph import Pass
from .frame.results import Frame, GBuffer, PendingFrame
from .gpu import structs
from .gpu.buffers import BufferPool
from .gpu.context import GpuContext
from .gpu.profile import DeviceProfile
from .motion.plan import motion_plan
from .motion.reference import render_reference
from .pipeline import build_plan
from .raster.rasterizer import Rasterizer, RasterJob, small_class
from .scene.model import RenderSettings, Scene
from .shadows.maps import ShadowMap, read_shadow_maps

__all__ = ["Frame", "GBuffer", "PendingFrame", "Renderer", "ShadowMap"]

class RenderOverrides(TypedDict, total=False):
    """What a render call may override of a scene's [render] settings (RenderSettings's
    fields, documented there); None leaves a setting as the scene has it."""

    width: int | None
    height: int | None
    background: tuple[float, float, float] | None
    shading: str | None
    supersample: int | None
    srgb: bool | None
    cull: str | None
    shadow_filter: str | None
    shadow_map_size: tuple[int, int] | int | str | None
    shadow_radius: float | None
    time: float | None
    motion_blur: int | None
    shutter: float | None
    fps: float | None
    motion_blur_method: str | None
    pixel_shader: str | None
    vertex_shader: str | None
    texture_filter: str | None


OVERRIDES = tuple(RenderOverrides.__annotations__)
assert set(OVERRIDES) == {f.name for f in dataclasses.fields(RenderSettings)}


def check_overrides(overrides: dict) -> None:
    """A TypeError naming the unknown keyword, its closest valid name and the list."""
    for key in overrides:
        if key not in OVERRIDES:
            close = difflib.get_close_matches(key, OVERRIDES, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise TypeError(f"unknown render setting {key!r}{hint}; the settings are "
                            f"{', '.join(OVERRIDES)}")


#: the knobs a renderer exposes as attributes (each a field of its DeviceProfile)
_KNOBS = ("work_group", "tile_size", "shadow_tile_size", "device_scan", "device_counts",
          "async_readback", "direct_shading", "small_triangles", "small_min_density",
          "setup_slots")


class Renderer:
    """Renders scenes on one OpenCL device.

    width, height   output size; None follows each scene's [render] settings
    device          index, 'platform:device' or part of a name (see clshade.gpu.device)

    ``profile`` (a frozen DeviceProfile) holds the device-derived knobs; the common ones are
    also attributes (``r.tile_size = 16``).  Each changes the cost, never the bytes.
    """

    def __init__(self, width: int | None = None, height: int | None = None,
                 device: str | int | None = None) -> None:
        if width is not None or height is not None:
            RenderSettings(width=width or 1, height=height or 1)  # validate early
        self.gpu = GpuContext(device)
        self.width, self.height = width, height
        self.profile = DeviceProfile.for_device(self.gpu.device)
        #: bytes of device memory frame buffers may take (default: 3/4 of the device's)
        self.memory_budget = int(self.gpu.device.global_mem_size * 0.75)
        self.buffers = BufferPool(self.gpu, keep_outgrown=self.profile.keep_outgrown)
        self.geometry = Geometry(self.buffers)
        self.rasterizer = Rasterizer()
        self._executor = Executor(self.gpu, self.buffers, self.geometry, self.rasterizer,
                                  lambda: self.profile, lambda: self.memory_budget,
                                  readers={"shadow_maps": read_shadow_maps})

    # ------------------------------------------------------------------ the device

    @property
    def device_entry(self):
        return self.gpu.entry

    @property
    def device(self):
        return self.gpu.device

    @property
    def ctx(self):
        return self.gpu.ctx

    @property
    def queue(self):
        return self.gpu.queue

    @property
    def programs(self):
        return self.gpu.programs

    @property
    def stages(self) -> list[Pass]:
        """The last frame's passes, in the order they ran, with their times."""
        return self._executor.stages

    @property
    def pass_times(self) -> bool:
        """Whether passes are timed on the device (the default): each pass's ms is then its
        kernels' device time plus its host time.  Off, the queues do not profile (each
        launch is cheaper for the host: about 5 us on an H100's driver) and ms is the host
        time alone."""
        return self.gpu.profiling

    @pass_times.setter
    def pass_times(self, on: bool) -> None:
        self.gpu.profiling = on

    def host_array(self, shape, dtype=np.uint8) -> np.ndarray:
        """A numpy array in host memory the device can copy into directly (page-locked on
        GPU drivers), e.g. for render(out=...) over many frames."""
        return self.gpu.host_array(shape, dtype)

    # ------------------------------------------------------------------ settings and plan

    def settings(self, scene: Scene, **overrides: Unpack[RenderOverrides]) -> RenderSettings:
        """The scene's [render] settings with this renderer's size and ``overrides`` applied."""
        check_overrides(overrides)
        changes = {k: v for k, v in overrides.items() if v is not None}
        if self.width is not None and "width" not in changes:
            changes["width"] = self.width
        if self.height is not None and "height" not in changes:
            changes["height"] = self.height
        return dataclasses.replace(scene.render, **changes)

    def plan(self, scene: Scene, outputs=("image",),
             **overrides: Unpack[RenderOverrides]) -> list[Pass]:
        """The passes render() would run for ``scene`` (for ``outputs``: 'image', 'linear',
        'gbuffer', 'velocity', 'shadow_maps'), in order, without running them."""
        st = self.settings(scene, **overrides)
        return build_plan(scene, st, motion_plan(scene, st), self.profile, frozenset(outputs))

    # ------------------------------------------------------------------ rendering

    def render(self, scene: Scene, out: np.ndarray | None = None,
               **overrides: Unpack[RenderOverrides]) -> np.ndarray:
        """The image as (H, W, 3) uint8.  Overrides: any [render] setting (width, height,
        shading, supersample, srgb, background, cull, shadow_*, time, motion_blur, shutter,
        fps, motion_blur_method).

        ``out``: an (H, W, 3) uint8 C-contiguous array to read the image into (and return)
        instead of a new one; from host_array() it is page-locked, which a GPU copies into
        about four times as fast as into ordinary memory."""
        return self.render_frame(scene, want_linear=False, out=out, **overrides).image

    def render_async(self, scene: Scene, out: np.ndarray | None = None,
                     **overrides: Unpack[RenderOverrides]) -> PendingFrame:
        """render(), but returning once the frame is queued: a PendingFrame whose result()
        is the image.  Queue frame N + 1 before taking frame N's result and the host's
        preparation of one overlaps the device's work on the other (on a CPU each frame
        still waits within itself where the rasteriser reads a count back; with
        device_counts, a GPU's default, it does not).  Read into a different ``out`` (e.g.
        two host_array()s in turn) for each frame in flight.  Sub-frame motion blur
        ("reference") is rendered at once."""
        return self.render_frame(scene, want_linear=False, out=out, wait=False, **overrides)

    def render_float(self, scene: Scene, **overrides: Unpack[RenderOverrides]) -> np.ndarray:
        """The image as (H, W, 3) float32 in [0, 1], before rounding to 8 bits."""
        return self.render_frame(scene, **overrides).linear

    def gbuffer(self, scene: Scene, **overrides: Unpack[RenderOverrides]) -> GBuffer:
        """Depth, normal, eye position and object index of every sample."""
        return self.render_frame(scene, want_gbuffer=True, **overrides).gbuffer

    def shadow_maps(self, scene: Scene,
                    **overrides: Unpack[RenderOverrides]) -> list[ShadowMap]:
        """The shadow maps a frame of ``scene`` renders, one per shadow-casting light."""
        return self.render_frame(scene, want_shadow_maps=True, **overrides).shadow_maps

    def velocity(self, scene: Scene, **overrides: Unpack[RenderOverrides]) -> np.ndarray:
        """(H*S, W*S, 2) float32 (S the supersampling): each sample's screen motion, in
        samples, over the exposure ending at ``time`` (see GBuffer.velocity); zero where
        nothing moves."""
        overrides["motion_blur"] = 0  # the frame at ``time`` itself, unblurred
        return self.render_frame(scene, want_gbuffer=True, want_velocity=True,
                                 **overrides).gbuffer.velocity

    def render_frame(self, scene: Scene, want_gbuffer: bool = False,
                     want_shadow_maps: bool = False, want_velocity: bool = False,
                     want_linear: bool = True, out: np.ndarray | None = None,
                     wait: bool = True,
                     **overrides: Unpack[RenderOverrides]) -> Frame | PendingFrame:
        """Render one frame; the image, its float values, the passes that ran, and the
        buffers asked for.  ``wait=False`` (the 8-bit image alone): a PendingFrame, as
        render_async() returns."""
        st = self.settings(scene, **overrides)
        if out is not None and (not isinstance(out, np.ndarray) or out.dtype != np.uint8
                                or out.shape != (st.height, st.width, 3)
                                or not out.flags.c_contiguous or not out.flags.writeable):
            raise ValueError(f"out must be a writeable C-contiguous ({st.height}, {st.width}, 3)"
                             f" uint8 array, got {getattr(out, 'dtype', type(out).__name__)} "
                             f"{getattr(out, 'shape', '')}")
        outputs = frozenset({"image"} | {name for name, on in (
            ("linear", want_linear), ("gbuffer", want_gbuffer),
            ("shadow_maps", want_shadow_maps), ("velocity", want_velocity)) if on})
        if not wait and outputs != {"image"}:
            raise ValueError("wait=False gives the 8-bit image alone")
        mp = motion_plan(scene, st)
        plan = build_plan(scene, st, mp, self.profile, outputs)
        spec = FrameSpec(scene.at(mp.render_time), scene, st, mp, mp.render_time, outputs, out)
        if mp.method == "reference":
            frame = render_reference(self._executor, spec, plan)
            return frame if wait else PendingFrame(self._executor, None, frame.image, plan)
        return self._executor.render(spec, plan, wait)

    # ------------------------------------------------------------------ the rasteriser alone

    def rasterize(self, clip: np.ndarray, triangles: np.ndarray, width: int, height: int,
                  cull: str = "none") -> tuple[np.ndarray, np.ndarray]:
        """Rasterise clip-space triangles alone: the setup, bin and raster stages.

        clip       (V, 4) float32 clip-space positions (reversed-Z, see kernels/clshade.h)
        triangles  (T, 3) vertex indices
        Returns (triangle, depth): per pixel the index of the visible triangle (-1 where none)
        and its z_ndc (-1 where none), both (height, width).
        """
        RenderSettings(width=width, height=height, cull=cull)  # validates
        clip = np.ascontiguousarray(clip, np.float32).reshape(-1, 4)
        tri = np.asarray(triangles, np.int64).reshape(-1, 3)
        if len(tri) and (tri.min() < 0 or tri.max() >= len(clip)):
            raise SceneError("a triangle refers to a vertex that does not exist", "triangles")
        if not np.isfinite(clip).all():
            raise SceneError("clip positions contain NaN or infinity", "clip")
        t4 = np.zeros((max(len(tri), 1), 4), np.uint32)
        t4[: len(tri), :3] = tri
        self.geometry.invalidate()  # the 'tris' buffer no longer holds a scene's meshes
        pool = self.buffers
        job = RasterJob(pool.upload("clip", clip), pool.upload("tris", t4), "tris", len(tri),
                        width, height, cull, self.profile.tile_size,
                        small=small_class(self.profile, len(tri), width * height))
        enc = Encoder(self.gpu, pool, self.profile)  # counts read back: no frame to wait for
        for stage in (self.rasterizer.setup, self.rasterizer.bin, self.rasterizer.fine):
            enc.begin(stage.__name__)
            stage(enc, job)
        n = width * height
        ids = pool.read(job.vis_id, np.uint32, n)
        depth = pool.read(pool["vis_depth"], np.float32, n)
        nsetup = job.sizing.records
        src = pool.read(job.setup, structs.TRI_SETUP, nsetup)["xy2f"][:, 2] if nsetup else None
        out = np.full(n, -1, np.int64)
        hit = ids != 0xFFFFFFFF
        if src is not None:
            out[hit] = src[ids[hit]]
        return out.reshape(height, width), depth.reshape(height, width)


def _knob(name: str) -> property:
    def get(self):
        return getattr(self.profile, name)

    def set_(self, value):
        self.profile = dataclasses.replace(self.profile, **{name: value})

    doc = f"The profile's ``{name}`` (see clshade.gpu.profile.DeviceProfile)."
    return property(get, set_, doc=doc)


for _name in _KNOBS:
    setattr(Renderer, _name, _knob(_name))
del _name
