"""The Renderer: one OpenCL context, its programs and buffers, rendering scenes frame by frame.

Device state lives here and only here.  Buffers are named, kept between frames and grown only
when a frame needs more, so a renderer renders any number of frames without growing memory.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from . import structs
from .device import pick_device
from .errors import DeviceError, SceneError
from .programs import ProgramCache
from .scene import RenderSettings, Scene
from .shadows import filter_of, light_faces, scene_bounds
from .stages import MotionPlan, Stage, active_lights, blur_tile, motion_plan, plan
from .structs import mat4

CULL = {"none": 0, "back": 1, "front": 2}


@dataclass
class GBuffer:
    """Per-sample surface data (supersampled size), float32 unless said otherwise.

    depth     (H, W)     z_ndc, reversed (1 on the near plane, 0 on the far plane); 0 if empty
    normal    (H, W, 3)  unit eye-space normal, facing the viewer; 0 where empty
    position  (H, W, 3)  eye-space position; 0 where empty
    object    (H, W)     int32 object index into scene.objects, -1 where empty
    triangle  (H, W)     int32 index of the visible triangle in the scene's concatenated
                         meshes (objects in order, each mesh's faces in order), -1 where empty
    velocity  (H, W, 2)  how far each sample's surface point moves on screen over the frame's
                         exposure, in samples (+x right, +y down); where no surface, the far
                         plane's motion under the camera's.  None unless velocities were
                         computed (motion blur by the velocity method, or asked for)
    color     (H, W, 3)  the lit samples before motion blur and resolve (not clamped; where
                         no surface, whatever shading left there: use ``object`` to mask)
    """

    depth: np.ndarray
    normal: np.ndarray
    position: np.ndarray
    object: np.ndarray
    triangle: np.ndarray
    velocity: np.ndarray | None = None
    color: np.ndarray | None = None


@dataclass
class ShadowMap:
    """One light's shadow map (the thesis's Fig. 11 shows one).

    light    index of the light among the scene's lights that emit anything
    depth    (faces, H, W) float32 z_ndc as stored: reversed (1 near, 0 far), -1 where empty
    linear   (faces, H, W) float32 distance along the light's axis, inf where empty
    faces    the ShadowFace frusta (view and projection matrices, near, far)
    """

    light: int
    depth: np.ndarray
    linear: np.ndarray
    faces: list


@dataclass
class Frame:
    image: np.ndarray          # (H, W, 3) uint8
    linear: np.ndarray | None  # (H, W, 3) float32, the values image was rounded from (None
                               # when render() asked for the 8-bit image alone)
    stages: list[Stage]
    gbuffer: GBuffer | None = None
    shadow_maps: list[ShadowMap] = field(default_factory=list)


class PendingFrame:
    """A frame Renderer.render_async() has queued on the device.  result() waits for it and
    returns the (H, W, 3) uint8 image; until then the host is free to queue the next frame,
    so its preparation overlaps this one's kernels."""

    def __init__(self, renderer, image: np.ndarray, event, stages: list[Stage],
                 events: dict, host_ms: dict) -> None:
        self._renderer, self.image, self._event = renderer, image, event
        self.stages, self._events, self._host_ms = stages, events, host_ms
        self._done = event is None
        self._counts = None  # (checks, host array, event): the counted passes' totals
        self._again = None  # renders the frame again, synchronously, into an array

    def done(self) -> bool:
        """Whether the image has arrived (result() would not wait)."""
        if not self._done:
            from pyopencl import command_execution_status as status

            events = [self._event] + ([self._counts[2]] if self._counts else [])
            self._done = all(e.command_execution_status == status.COMPLETE for e in events)
        return self._done

    def result(self) -> np.ndarray:
        """Wait for the frame; its stages' times are then set (and the renderer's .stages)."""
        if self._event is not None:
            self._event.wait()
            self._event = None
            self._done = True
            counts, self._counts = self._counts, None
            if counts is not None and self._renderer._checked_counts(*counts):
                self._again(self.image)  # a pass did not fit: rendered again, waited for
            else:
                _time_stages(self.stages, self._events, self._host_ms)
        self._renderer.stages = self.stages
        return self.image


def _time_stages(stages: list[Stage], events: dict, host_ms: dict) -> None:
    for s in stages:
        s.ms = host_ms[s.name] + sum(
            (e.profile.end - e.profile.start) * 1e-6 for e in events[s.name])


def _tile_side(name: str, value) -> int:
    """A rasteriser tile side (4, 8 or 16 pixels), checked."""
    if value not in (4, 8, 16):
        raise ValueError(f"{name} must be 4, 8 or 16, got {value!r}")
    return int(value)


def _check_pairs(total: int) -> int:
    """A pass's triangle-tile pairs, which index the bin lists with 32 bits."""
    if total >= 2**32:
        raise DeviceError(f"{total} triangle-tile pairs overflow the bin lists; "
                          "render smaller or with fewer triangles")
    return total


def _pass_buffer(name: str, depth_only: bool) -> str:
    """A rasteriser pass's buffer: the shadow passes' own ('sm_...'), so the view's records
    and ids outlive them."""
    return "sm_" + name if depth_only else name


def _room(n: int, extra: int) -> int:
    """Room for ``n`` items and some to spare: the capacity a counted pass is given."""
    return n + n // 4 + extra


def _f4(v) -> np.ndarray:
    import pyopencl.cltypes as ct

    a = np.zeros(4, np.float32)
    a[: len(v)] = v
    return a.view(ct.float4)[0]


class Renderer:
    """Renders scenes on one OpenCL device.

    width, height   output size; None follows each scene's [render] settings
    device          index, 'platform:device' or part of a name (see clshade.device)
    """

    def __init__(self, width: int | None = None, height: int | None = None,
                 device: str | int | None = None) -> None:
        import pyopencl as cl

        self._cl = cl
        self.device_entry = pick_device(device)
        self.device = self.device_entry.device
        try:
            self.ctx = cl.Context([self.device])
            self.queue = cl.CommandQueue(
                self.ctx, properties=cl.command_queue_properties.PROFILING_ENABLE)
        except cl.Error as exc:
            raise DeviceError(f"cannot open {self.device_entry.label}: {exc}") from None
        self.width, self.height = width, height
        #: bytes of device memory frame buffers may take (default: 3/4 of the device's)
        self.memory_budget = int(self.device.global_mem_size * 0.75)
        if width is not None or height is not None:
            RenderSettings(width=width or 1, height=height or 1)  # validate early
        self.programs = ProgramCache(self.ctx)
        #: work-group size of the per-sample and per-tile kernels (None: the driver's choice);
        #: used where it divides the work (the kernels have no bounds checks to pad for)
        self.work_group: int | None = None
        #: binning work-items per triangle (raster.cl): 1 on a CPU, 256 on a GPU
        self._bin_split = 1 if self.device.type & cl.device_type.CPU else 256
        #: prefix sums of the rasteriser's counts on the device (scan.cl) rather than on the
        #: host: on a GPU only the totals travel; on a CPU the host's cumsum is as fast
        self.device_scan = not self.device.type & cl.device_type.CPU
        #: with device_scan, a frame's rasteriser passes size their buffers from the frame
        #: before (with room to spare) instead of reading each pass's counts back: the host
        #: queues the whole frame without a wait, reads the counts with the image, and in the
        #: rare frame whose triangles did not fit (the first of a new size or scene, or one
        #: whose geometry grew) renders again, reading them back.  The same bytes either way.
        self.device_counts = self.device_scan
        self._capacity: dict = {}  # pass -> (TriSetup records, bin-list entries) of room
        self._checks: list | None = None  # this frame's counted passes, while it is queued
        self._stats_pool: list = []  # page-locked arrays the counts are read into
        #: fine-raster work-items per tile (raster.cl): 1 on a CPU, one a row on a GPU
        self._raster_split = 1 if self.device.type & cl.device_type.CPU else 16
        self._tile_size = 8
        # shadow maps (depth alone) in 16-pixel tiles on a CPU, where the 16-wide rows fill
        # an AVX-512 register and binning visits a quarter of the tiles: 0.8 ms less of a
        # 1024^2 map (bench/test_workgroups.py); the view keeps 8, cheaper for its ids
        # (8 under Oclgrind too, whose uninitialised-value check misreads 16-lane vectors)
        self._shadow_tile_size = 16 if self.device.type & cl.device_type.CPU else 8
        if self.device.platform.name == "Oclgrind":
            self._shadow_tile_size = 8
        #: light pixels straight from the visibility buffer (shade.cl's shade_visible) where
        #: nothing reads the G-buffer or the float image (render() of a frame with one sample
        #: a pixel, per-pixel shading and no motion blur): the same bytes, less memory traffic
        self.direct_shading = True
        self._depth_only_shadows = True  # shadow maps rasterised without triangle ids
        self._scan_group = 256  # work-group size of scan.cl (SCAN_GROUP)
        # Oclgrind's uninitialised-value check keeps a freed buffer's shadow memory for the
        # next buffer that takes its slot, so a larger one reads as unwritten past the old
        # size.  Under Oclgrind outgrown buffers are kept, not freed (tests only).
        self._outgrown = [] if self.device.platform.name == "Oclgrind" else None
        self._staged: list = []
        self._kernels: dict = {}
        #: sub-buffers of the shadow atlas the shadow passes render into, on a CPU, where the
        #: copy they save costs 0.3 ms a 1024^2 map (None: render, then copy with place_map;
        #: on a GPU the copy takes microseconds, and NVIDIA's driver (580, H200) crashed
        #: releasing such sub-buffers).  Created before _buffers, so they go first.
        self._atlas_views: dict | None = {} if self.device.type & cl.device_type.CPU else None
        #: render_async() reads its image on a second queue, from one of two output buffers
        #: in turn, so the next frame's kernels need not queue behind a 25 MB (4K) read: on
        #: a GPU, whose copy engine then overlaps the kernels.  On a CPU the copy takes the
        #: same threads as the kernels, so it stays on the one queue.
        self.async_readback = not self.device.type & cl.device_type.CPU
        self._read_queue = None
        self._read_slot = 0
        self._read_events: list = [None, None]  # each output slot's copy still in flight
        self._buffers: dict = {}
        self._geometry_key = None
        self._ncasters = 0
        self.stages: list[Stage] = []

    # ------------------------------------------------------------------ settings and plan

    def settings(self, scene: Scene, **overrides) -> RenderSettings:
        """The scene's [render] settings with this renderer's size and ``overrides`` applied."""
        changes = {k: v for k, v in overrides.items() if v is not None}
        if self.width is not None and "width" not in changes:
            changes["width"] = self.width
        if self.height is not None and "height" not in changes:
            changes["height"] = self.height
        return dataclasses.replace(scene.render, **changes)

    def plan(self, scene: Scene, **overrides) -> list[Stage]:
        """The stages render() would run for ``scene``, without running them."""
        return plan(scene, self.settings(scene, **overrides), direct=self.direct_shading)

    # ------------------------------------------------------------------ public rendering

    def render(self, scene: Scene, out: np.ndarray | None = None, **overrides) -> np.ndarray:
        """The image as (H, W, 3) uint8.  Overrides: any [render] setting (width, height,
        shading, supersample, srgb, background, cull, shadow_*, time, motion_blur, shutter,
        fps, motion_blur_method).

        ``out``: an (H, W, 3) uint8 C-contiguous array to read the image into (and return)
        instead of a new one; from host_array() it is page-locked, which a GPU copies into
        about four times as fast as into ordinary memory."""
        return self.render_frame(scene, want_linear=False, out=out, **overrides).image

    def render_async(self, scene: Scene, out: np.ndarray | None = None,
                     **overrides) -> PendingFrame:
        """render(), but returning once the frame is queued: a PendingFrame whose result()
        is the image.  Queue frame N + 1 before taking frame N's result and the host's
        preparation of one overlaps the device's work on the other (a sequence renders at
        the device's pace; on a CPU each frame still waits within itself where the rasteriser
        reads a count back, on a GPU (device_counts) it does not).  Read into a different
        ``out`` (e.g. two host_array()s in turn) for each frame in flight.  Sub-frame motion
        blur ("reference") is rendered at once."""
        return self.render_frame(scene, want_linear=False, out=out, wait=False, **overrides)

    def host_array(self, shape, dtype=np.uint8) -> np.ndarray:
        """A numpy array in host memory the device can copy into directly (an OpenCL buffer
        allocated with ALLOC_HOST_PTR and mapped: page-locked on GPU drivers), e.g. for
        render(out=...) over many frames.  It stays valid while the array lives."""
        cl = self._cl
        shape = tuple(int(v) for v in np.atleast_1d(shape))
        nbytes = int(np.prod(shape)) * np.dtype(dtype).itemsize
        buf = cl.Buffer(self.ctx, cl.mem_flags.READ_WRITE | cl.mem_flags.ALLOC_HOST_PTR,
                        max(nbytes, 1))
        arr, _ = cl.enqueue_map_buffer(self.queue, buf, cl.map_flags.READ | cl.map_flags.WRITE,
                                       0, shape, dtype, is_blocking=True)
        return arr

    def render_float(self, scene: Scene, **overrides) -> np.ndarray:
        """The image as (H, W, 3) float32 in [0, 1], before rounding to 8 bits."""
        return self.render_frame(scene, **overrides).linear

    def gbuffer(self, scene: Scene, **overrides) -> GBuffer:
        """Depth, normal, eye position and object index of every sample."""
        return self.render_frame(scene, want_gbuffer=True, **overrides).gbuffer

    def shadow_maps(self, scene: Scene, **overrides) -> list[ShadowMap]:
        """The shadow maps a frame of ``scene`` renders, one per shadow-casting light."""
        return self.render_frame(scene, want_shadow_maps=True, **overrides).shadow_maps

    def velocity(self, scene: Scene, **overrides) -> np.ndarray:
        """(H*S, W*S, 2) float32 (S the supersampling): each sample's screen motion, in
        samples, over the exposure ending at ``time`` (see GBuffer.velocity); zero where
        nothing moves."""
        overrides["motion_blur"] = 0  # the frame at ``time`` itself, unblurred
        return self.render_frame(scene, want_gbuffer=True, want_velocity=True,
                                 **overrides).gbuffer.velocity

    def render_frame(self, scene: Scene, want_gbuffer: bool = False,
                     want_shadow_maps: bool = False, want_velocity: bool = False,
                     want_linear: bool = True, out: np.ndarray | None = None,
                     wait: bool = True, **overrides) -> Frame | PendingFrame:
        """Render one frame; the image, its float values, the stages that ran, and the
        buffers asked for.  ``wait=False`` (the 8-bit image alone): a PendingFrame, as
        render_async() returns."""
        st = self.settings(scene, **overrides)
        if out is not None and (not isinstance(out, np.ndarray) or out.dtype != np.uint8
                                or out.shape != (st.height, st.width, 3)
                                or not out.flags.c_contiguous or not out.flags.writeable):
            raise ValueError(f"out must be a writeable C-contiguous ({st.height}, {st.width}, 3)"
                             f" uint8 array, got {getattr(out, 'dtype', type(out).__name__)} "
                             f"{getattr(out, 'shape', '')}")
        mp = motion_plan(scene, st, want_velocity)
        stages = plan(scene, st, mp, direct=self.direct_shading and not want_gbuffer
                      and not want_linear)
        if not wait and (want_gbuffer or want_shadow_maps or want_linear):
            raise ValueError("wait=False gives the 8-bit image alone")
        if mp.method == "reference":
            frame = self._reference(scene, st, mp, stages, want_gbuffer, want_shadow_maps)
            if out is not None:
                out[...] = frame.image
                frame.image = out
        else:
            frame = self._run(scene.at(mp.render_time), st, stages, want_gbuffer,
                              want_shadow_maps, mp, scene, want_linear, mp.render_time, out,
                              wait)
        if isinstance(frame, PendingFrame):
            return frame
        self.stages = stages
        return frame if wait else PendingFrame(self, frame.image, None, stages, {}, {})

    def _reference(self, scene, st, mp, stages, want_gbuffer, want_shadow_maps) -> Frame:
        """The exposure as the mean of motion_blur sub-frames rendered at evenly spread
        times: ground truth for the image-space methods."""
        sub = dataclasses.replace(st, motion_blur=0, srgb=False)
        times = mp.exposure.subframes(st.motion_blur)
        middle = min(range(len(times)), key=lambda i: abs(times[i] - mp.exposure.mid))
        static = [s for s in stages if s.name not in ("average",)]
        ms = dict.fromkeys((s.name for s in stages), 0.0)
        acc, keep = None, None
        for i, t in enumerate(times):
            sub_stages = [dataclasses.replace(s, ms=0.0) for s in static]
            f = self._run(scene.at(t), sub, sub_stages, want_gbuffer and i == middle,
                          want_shadow_maps and i == middle, time_s=t)
            for s in sub_stages:
                ms[s.name] += s.ms
            t0 = time.perf_counter()
            acc = f.linear.astype(np.float64) if acc is None else acc + f.linear
            ms["average"] += (time.perf_counter() - t0) * 1e3
            if i == middle:
                keep = f
        lin = (acc / len(times)).astype(np.float32)
        if st.srgb:
            lin = np.where(lin <= 0.0031308, 12.92 * lin,
                           1.055 * np.power(lin, 1 / 2.4) - 0.055).astype(np.float32)
        lin = np.clip(lin, 0.0, 1.0)
        img = np.rint(lin * 255.0).astype(np.uint8)
        for s in stages:
            s.ms = ms[s.name]
        return Frame(img, lin, stages, keep.gbuffer, keep.shadow_maps)

    # ------------------------------------------------------------------ device plumbing

    def _kernel(self, name: str, entry: str, defines: dict | None = None,
                inserts: dict | None = None):
        from .programs import _fingerprint

        key = (name, entry, tuple(sorted(defines.items())) if defines else (),
               _fingerprint(inserts) if inserts else ())
        k = self._kernels.get(key)
        if k is None:  # built once per renderer (a frame fetches ~50 kernels)
            from .paths import kernel_dir
            from .programs import scalar_arg_dtypes

            k = self._cl.Kernel(self.programs.get(name, defines, inserts), entry)
            dtypes = scalar_arg_dtypes((kernel_dir() / name).read_text(), entry)
            if dtypes is not None:
                k.set_scalar_arg_dtypes(dtypes)  # scalars packed directly: a cheap launch
            self._kernels[key] = k
        return k

    @property
    def tile_size(self) -> int:
        """The rasteriser's screen tiles, tile_size x tile_size pixels: 4, 8 (the default) or
        16.  The image is the same bytes at every size; only the cost changes."""
        return self._tile_size

    @tile_size.setter
    def tile_size(self, value: int) -> None:
        self._tile_size = _tile_side("tile_size", value)

    @property
    def shadow_tile_size(self) -> int:
        """The tiles of the shadow passes' rasteriser (4, 8 or 16; 16 on a CPU, else 8):
        tile_size's, for the shadow maps.  The maps are the same bytes at every size."""
        return self._shadow_tile_size

    @shadow_tile_size.setter
    def shadow_tile_size(self, value: int) -> None:
        self._shadow_tile_size = _tile_side("shadow_tile_size", value)

    @staticmethod
    def _raster_defines(ts: int) -> dict | None:
        return None if ts == 8 else {"TILE_SIZE": ts}

    def _local(self, n: int):
        g = self.work_group
        return (g,) if g and n % g == 0 and g <= self.device.max_work_group_size else None

    def _buffer(self, name: str, nbytes: int):
        """A named device buffer of at least ``nbytes``, reused across frames."""
        nbytes = max(int(nbytes), 16)
        buf = self._buffers.get(name)
        if buf is not None and buf.size >= nbytes:
            return buf
        if nbytes > self.device.max_mem_alloc_size:
            limit = self.device.max_mem_alloc_size / 2**20
            raise DeviceError(f"buffer '{name}' needs {nbytes / 2**20:.0f} MiB, more than the "
                              f"device's largest allocation ({limit:.0f} MiB); "
                              "render smaller or with less supersampling")
        if buf is not None:
            if self._atlas_views and self._atlas_views.get("atlas") is buf:
                self._drop_atlas_views()
            if self._outgrown is None:
                buf.release()
            else:
                self._outgrown.append(buf)
        try:
            buf = self._cl.Buffer(self.ctx, self._cl.mem_flags.READ_WRITE, nbytes)
        except self._cl.Error as exc:
            raise DeviceError(f"cannot allocate {nbytes / 2**20:.0f} MiB for '{name}': "
                              f"{exc}") from None
        self._buffers[name] = buf
        return buf

    def _upload(self, name: str, array: np.ndarray):
        """Copy ``array`` into the buffer ``name`` without waiting (pyopencl keeps the array
        alive until the copy is done; the queue is in order, so kernels see it)."""
        a = np.ascontiguousarray(array)
        buf = self._buffer(name, a.nbytes)
        if a.nbytes:
            self._cl.enqueue_copy(self.queue, buf, a, is_blocking=False)
        return buf

    def _stage(self, name: str, array: np.ndarray):
        """Queue ``array`` for the buffer ``name`` (returned, allocated now): a frame's
        constants reach the device in one copy, _flush_staged(), before its first kernel."""
        a = np.ascontiguousarray(array)
        self._staged.append((name, a))
        return self._buffer(name, a.nbytes)

    def _flush_staged(self) -> None:
        """One host-to-device copy of every staged array, then device-side copies into their
        buffers: a GPU driver spends 50-100 us on each copy from host memory, and a frame
        has a dozen small ones."""
        staged, self._staged = self._staged, []
        offsets, total = [], 0
        for _, a in staged:
            offsets.append(total)
            total += -(-a.nbytes // 256) * 256
        if not total:
            return
        host = np.empty(total, np.uint8)
        for (_, a), off in zip(staged, offsets, strict=True):
            host[off:off + a.nbytes] = a.reshape(-1).view(np.uint8)
        src = self._buffer("frame_constants", total)
        self._cl.enqueue_copy(self.queue, src, host, is_blocking=False)
        for (name, a), off in zip(staged, offsets, strict=True):
            if a.nbytes:
                self._cl.enqueue_copy(self.queue, self._buffers[name], src, byte_count=a.nbytes,
                                      src_offset=off)

    def _read(self, buf, dtype, count: int) -> np.ndarray:
        out = np.empty(count, dtype)
        if count:
            self._cl.enqueue_copy(self.queue, out, buf)
        return out

    def _geometry(self, scene: Scene) -> tuple[int, int]:
        """Upload the concatenated meshes once per distinct set of meshes."""
        key = tuple((id(o.mesh), o.cast_shadows) for o in scene.objects)
        meshes = [o.mesh for o in scene.objects]
        nv = sum(len(m.positions) for m in meshes)
        nt = sum(m.triangle_count for m in meshes)
        if key != self._geometry_key:
            pos = np.zeros((max(nv, 1), 4), np.float32)
            nrm = np.zeros((max(nv, 1), 4), np.float32)
            vobj = np.zeros(max(nv, 1), np.uint32)
            tris = np.zeros((max(nt, 1), 4), np.uint32)
            v0 = t0 = 0
            for i, m in enumerate(meshes):
                n, t = len(m.positions), m.triangle_count
                pos[v0:v0 + n, :3], nrm[v0:v0 + n, :3] = m.positions, m.normals
                vobj[v0:v0 + n] = i
                tris[t0:t0 + t, :3] = m.faces + v0
                tris[t0:t0 + t, 3] = i
                v0, t0 = v0 + n, t0 + t
            casters = np.concatenate(
                [np.full(m.triangle_count, o.cast_shadows)
                 for o, m in zip(scene.objects, meshes, strict=True)]
                or [np.zeros(0, bool)])
            ctris = tris[: len(casters)][casters] if nt else tris[:0]
            self._ncasters = len(ctris)
            for name, a in (("positions", pos), ("normals", nrm), ("vertex_obj", vobj),
                            ("tris", tris), ("caster_tris", ctris)):
                self._upload(name, a)
            self._geometry_key = key
            # hold the meshes: while they live their id()s cannot be reused by new meshes
            # (a freed mesh's id going to a new one would leave the old geometry in place)
            self._geometry_meshes = meshes
        return nv, nt

    def _check_capacity(self, w: int, h: int, ss: int, motion: bool = False) -> None:
        # per sample: visibility depth + id, G-buffer depth, normal, position, object,
        # triangle, colour (and velocity and blurred colour); per output pixel: float and
        # 8-bit results
        per = 8 + 4 + 16 + 16 + 4 + 4 + 16 + (44 if motion else 0)
        need = w * h * per + (w // ss) * (h // ss) * 20
        if need > self.memory_budget:
            raise DeviceError(
                f"a {w // ss}x{h // ss} image with {ss}x{ss} supersampling needs "
                f"{need / 2**20:.0f} MiB of frame buffers, more than this device's budget of "
                f"{self.memory_budget / 2**20:.0f} MiB; render smaller or with less supersampling")

    # ------------------------------------------------------------------ the frame

    def _rasterize(self, clip, nt: int, w: int, h: int, cull_mode: str, events: dict,
                   host_ms: dict, tris_name: str = "tris", stage: str = "",
                   depth_only: bool = False, depth_out=None, sync: bool = False):
        """setup -> bin -> raster over clip-space vertices and a triangle buffer.

        Events and host time go to ``stage`` if given, else to setup, bin and raster.
        ``depth_only``: vis_depth alone (shadow maps), vis_id left unwritten.
        ``depth_out``: the buffer the depth goes to (default the 'vis_depth' buffer).
        The host reads the record and list totals back to size the buffers (two waits),
        except with device_counts in a frame (``_checks`` a list) for a pass whose sizes an
        earlier frame gave (_rasterize_counted); ``sync`` forces the read-backs."""
        ev = {k: events[stage or k] for k in ("setup", "bin", "raster")}
        hm = {k: stage or k for k in ("setup", "bin", "raster")}
        tris = self._buffer(tris_name, 0)
        q, b = self.queue, self._buffer
        cull = np.int32(CULL[cull_mode])
        ts = self._shadow_tile_size if depth_only else self._tile_size
        counted = bool(nt and self.device_counts and not sync and self._checks is not None)
        key = (len(self._checks), w, h, nt, tris_name, cull_mode, ts, depth_only) \
            if counted else None
        caps = self._capacity.get(key) if counted else None
        if caps is not None:
            return self._rasterize_counted(clip, nt, w, h, cull, ev, key, caps, tris, ts,
                                           depth_only, depth_out)
        # clipping and setup: count, scan, write
        nsetup = 0
        if nt:
            counts = b("tri_counts", 4 * nt)
            k = self._kernel("setup.cl", "count_triangles")
            ev["setup"].append(k(q, (nt,), None, clip, tris, np.uint32(nt),
                                     np.int32(w), np.int32(h), cull, counts))
            _, nsetup = self._exclusive_scan(counts, nt, "tri_offsets", ev["setup"], host_ms,
                                             hm["setup"])
        setup = b(_pass_buffer("setup", depth_only), structs.TRI_SETUP.itemsize * nsetup)
        if nsetup:
            k = self._kernel("setup.cl", "setup_triangles")
            ev["setup"].append(k(q, (nt,), None, clip, tris, np.uint32(nt),
                                     np.int32(w), np.int32(h), cull, b("tri_offsets", 0), setup))

        # binning: count, scan, write
        rdef = self._raster_defines(ts)
        tiles_x, tiles_y = -(-w // ts), -(-h // ts)
        ntiles = tiles_x * tiles_y
        tile_counts = b("tile_counts", 4 * ntiles)
        tile_offsets = b("tile_offsets", 4 * ntiles)
        tile_tris = b("tile_tris", 4)
        clear = self._kernel("raster.cl", "clear_counts", rdef)
        ev["bin"].append(clear(q, (ntiles,), None, tile_counts, np.uint32(ntiles)))
        if nsetup:
            k = self._kernel("raster.cl", "bin_count", rdef)
            ev["bin"].append(k(q, (nsetup, self._bin_split), None, setup, np.uint32(nsetup),
                                   np.int32(tiles_x), tile_counts))
            tile_offsets, total = self._exclusive_scan(tile_counts, ntiles, "tile_offsets",
                                                       ev["bin"], host_ms, hm["bin"])
            _check_pairs(total)
            cursor = b("tile_cursor", 4 * ntiles)
            ev["bin"].append(self._cl.enqueue_copy(q, cursor, tile_offsets,
                                                   byte_count=4 * ntiles))
            tile_tris = b("tile_tris", 4 * total)
            k = self._kernel("raster.cl", "bin_write", rdef)
            ev["bin"].append(k(q, (nsetup, self._bin_split), None, setup, np.uint32(nsetup),
                                   np.int32(tiles_x), cursor, tile_tris))
        else:  # empty lists: every tile's offset 0 (read, though no entry is)
            ev["bin"].append(clear(q, (ntiles,), None, tile_offsets, np.uint32(ntiles)))

        vis_id = self._fine_raster(setup, tile_offsets, tile_counts, tile_tris, w, h, ts,
                                   depth_only, depth_out, ev["raster"])
        if counted:  # room for later frames (forgotten wholesale past 256 passes' worth)
            if len(self._capacity) >= 256:
                self._capacity.clear()
            self._capacity[key] = (_room(nsetup, 256), _room(total if nsetup else 0, 1024))
            self._checks.append(None)  # a pass the host sized itself: nothing to check
        return setup, vis_id, nsetup

    def _rasterize_counted(self, clip, nt, w, h, cull, ev, key, caps, tris, ts, depth_only,
                           depth_out):
        """_rasterize without read-backs: the records and bin lists go into buffers sized
        from an earlier frame (``caps``), the capped kernels write what fits, and the totals
        go to the 'count_stats' buffer, which the host reads with the image (_finish) and,
        where one did not fit, renders the frame again with more room."""
        q, b = self.queue, self._buffer
        cap_s, cap_p = caps
        slot = 2 * len(self._checks)
        self._checks.append((key, slot, caps))
        stats = b("count_stats", 0)
        counts = b("tri_counts", 4 * nt)
        k = self._kernel("setup.cl", "count_triangles")
        ev["setup"].append(k(q, (nt,), None, clip, tris, np.uint32(nt), np.int32(w),
                             np.int32(h), cull, counts))
        offsets, total = self._device_scan(counts, nt, "tri_offsets", ev["setup"])
        setup = b(_pass_buffer("setup", depth_only), structs.TRI_SETUP.itemsize * cap_s)
        k = self._kernel("setup.cl", "setup_triangles_capped")
        ev["setup"].append(k(q, (max(nt, cap_s),), None, clip, tris, np.uint32(nt),
                             np.int32(w), np.int32(h), cull, offsets, setup, np.uint32(cap_s),
                             total, stats, np.uint32(slot)))

        rdef = self._raster_defines(ts)
        tiles_x, tiles_y = -(-w // ts), -(-h // ts)
        ntiles = tiles_x * tiles_y
        tile_counts = b("tile_counts", 4 * ntiles)
        clear = self._kernel("raster.cl", "clear_counts", rdef)
        ev["bin"].append(clear(q, (ntiles,), None, tile_counts, np.uint32(ntiles)))
        k = self._kernel("raster.cl", "bin_count", rdef)
        ev["bin"].append(k(q, (cap_s, self._bin_split), None, setup, np.uint32(cap_s),
                           np.int32(tiles_x), tile_counts))
        tile_offsets, total = self._device_scan(tile_counts, ntiles, "tile_offsets", ev["bin"])
        k = self._kernel("raster.cl", "check_bins", rdef)
        ev["bin"].append(k(q, (ntiles,), None, tile_counts, np.uint32(ntiles),
                           np.uint32(cap_p), total, stats, np.uint32(slot + 1)))
        cursor = b("tile_cursor", 4 * ntiles)
        ev["bin"].append(self._cl.enqueue_copy(q, cursor, tile_offsets, byte_count=4 * ntiles))
        tile_tris = b("tile_tris", 4 * cap_p)
        k = self._kernel("raster.cl", "bin_write_capped", rdef)
        ev["bin"].append(k(q, (cap_s, self._bin_split), None, setup, np.uint32(cap_s),
                           np.int32(tiles_x), cursor, tile_tris, np.uint32(cap_p)))

        vis_id = self._fine_raster(setup, tile_offsets, tile_counts, tile_tris, w, h, ts,
                                   depth_only, depth_out, ev["raster"])
        return setup, vis_id, None

    def _fine_raster(self, setup, tile_offsets, tile_counts, tile_tris, w, h, ts, depth_only,
                     depth_out, events):
        """The fine raster of a pass whose lists are binned: depth into ``depth_out`` (else
        the pass's 'vis_depth'), ids into its 'vis_id', which it returns."""
        b = self._buffer
        tiles_x, ntiles = -(-w // ts), -(-w // ts) * -(-h // ts)
        vis_depth = (b(_pass_buffer("vis_depth", depth_only), 4 * w * h) if depth_out is None
                     else depth_out)
        vis_id = b(_pass_buffer("vis_id", depth_only), 4 * w * h)
        rdef = self._raster_defines(ts)
        if depth_only and self._depth_only_shadows:
            rdef = dict(rdef or {}, DEPTH_ONLY=1)
        k = self._kernel("raster.cl", "fine_raster", rdef)
        split = min(self._raster_split, ts)
        local = (self._local(ntiles)[0], 1) if self._local(ntiles) else None
        events.append(k(self.queue, (ntiles, split), local, setup, tile_offsets, tile_counts,
                        tile_tris, np.int32(tiles_x), np.int32(w), np.int32(h), vis_depth,
                        vis_id))
        return vis_id

    def _checked_counts(self, checks, counts, event) -> bool:
        """Wait for a frame's counts; whether a pass did not fit (the array goes back to
        the pool either way)."""
        event.wait()
        try:
            return self._overflowed(checks, counts)
        finally:
            self._stats_pool.append(counts)

    def _overflowed(self, checks, stats) -> bool:
        """Whether a counted pass's records or lists did not fit; such a pass forgets its
        sizes, so the frame rendered again sizes it from read-backs (and learns new room)."""
        overflow = False
        for check in checks:
            if check is None:
                continue
            key, slot, (cap_s, cap_p) = check
            need_s, need_p = int(stats[slot]), _check_pairs(int(stats[slot + 1]))
            if need_s > cap_s or need_p > cap_p:  # the pass is sized on the host again
                if self._capacity.get(key) == (cap_s, cap_p):
                    del self._capacity[key]
                overflow = True
        return overflow

    def _exclusive_scan(self, counts, n: int, name: str, events: list, host_ms: dict,
                        stage: str):
        """Exclusive prefix sums of the uint ``counts[0..n)`` into the buffer ``name``; returns
        it and the total (an int, read back: the host sizes the next buffer by it)."""
        q = self.queue
        if not self.device_scan:
            out = self._buffer(name, 4 * n)
            # one wait for the device (the read; the queue is in order), none for the upload:
            # on PoCL each wait costs a wake-up of its threads
            c = self._read(counts, np.uint32, n)
            t0 = time.perf_counter()
            offsets = np.zeros(n, np.uint32)
            np.cumsum(c[:-1], out=offsets[1:])
            self._cl.enqueue_copy(q, out, offsets, is_blocking=False)
            host_ms[stage] += (time.perf_counter() - t0) * 1e3
            return out, int(c.sum(dtype=np.uint64))
        out, total_buf = self._device_scan(counts, n, name, events)
        total = np.zeros(1, np.uint64)
        self._cl.enqueue_copy(q, total, total_buf)
        return out, int(total[0])

    def _device_scan(self, counts, n: int, name: str, events: list):
        """Exclusive prefix sums of ``counts[0..n)`` into the buffer ``name`` on the device
        (scan.cl); returns it and the buffer whose first ulong is the total."""
        q, b = self.queue, self._buffer
        out = b(name, 4 * n)
        g = self._scan_group
        defines = {"SCAN_GROUP": g}

        def scan(src, m, dst, entry, add_entry, level):
            blocks = -(-m // (4 * g))
            sums = b(f"scan_sums{level}", 8 * blocks)
            k = self._kernel("scan.cl", entry, defines)
            events.append(k(q, (g * blocks,), (g,), src, np.uint32(m), dst, sums))
            if blocks == 1:
                return sums
            offsets = b(f"scan_offsets{level}", 8 * blocks)
            total = scan(sums, blocks, offsets, "scan_sums", "add_sum_offsets", level + 1)
            k = self._kernel("scan.cl", add_entry, defines)
            events.append(k(q, (m,), None, dst, np.uint32(m), offsets))
            return total

        return out, scan(counts, n, out, "scan_counts", "add_offsets", 0)

    def rasterize(self, clip: np.ndarray, triangles: np.ndarray, width: int, height: int,
                  cull: str = "none") -> tuple[np.ndarray, np.ndarray]:
        """Rasterise clip-space triangles alone: the setup, bin and raster stages.

        clip       (V, 4) float32 clip-space positions (reversed-Z, see kernels/clshade.h)
        triangles  (T, 3) vertex indices
        Returns (triangle, depth): per pixel the index of the visible triangle (-1 where none)
        and its z_ndc (-1 where none), both (height, width).
        """
        from .scene import RenderSettings

        RenderSettings(width=width, height=height, cull=cull)  # validates
        clip = np.ascontiguousarray(clip, np.float32).reshape(-1, 4)
        tri = np.asarray(triangles, np.int64).reshape(-1, 3)
        if len(tri) and (tri.min() < 0 or tri.max() >= len(clip)):
            raise SceneError("a triangle refers to a vertex that does not exist", "triangles")
        if not np.isfinite(clip).all():
            raise SceneError("clip positions contain NaN or infinity", "clip")
        t4 = np.zeros((max(len(tri), 1), 4), np.uint32)
        t4[: len(tri), :3] = tri
        self._geometry_key = None  # the 'tris' buffer no longer holds a scene's meshes
        self._upload("tris", t4)
        cbuf = self._upload("clip", clip)
        events = {"setup": [], "bin": [], "raster": []}
        host = {"setup": 0.0, "bin": 0.0, "raster": 0.0}
        setup, vis_id, nsetup = self._rasterize(cbuf, len(tri), width, height, cull, events, host,
                                                sync=True)
        n = width * height
        ids = self._read(vis_id, np.uint32, n)
        depth = self._read(self._buffers["vis_depth"], np.float32, n)
        src = self._read(setup, structs.TRI_SETUP, nsetup)["xy2f"][:, 2] if nsetup else None
        out = np.full(n, -1, np.int64)
        hit = ids != 0xFFFFFFFF
        if src is not None:
            out[hit] = src[ids[hit]]
        return out.reshape(height, width), depth.reshape(height, width)


    def _run(self, scene: Scene, st: RenderSettings, stages: list[Stage],
             want_gbuffer: bool, want_shadow_maps: bool = False, mp: MotionPlan | None = None,
             source: Scene | None = None, want_linear: bool = True,
             time_s: float | None = None, out: np.ndarray | None = None,
             wait: bool = True) -> Frame | PendingFrame:
        """One frame of the still ``scene``; ``mp`` and ``source`` (the scene with its
        motion) drive the velocity and blur stages.  Rendered again, synchronously, where a
        counted pass's triangles did not fit (see device_counts)."""
        def again(into):
            return self._run(scene, st, stages, want_gbuffer, want_shadow_maps, mp, source,
                             want_linear, time_s, into, True)

        frame = self._run_once(scene, st, stages, want_gbuffer, want_shadow_maps, mp, source,
                               want_linear, time_s, out, wait)
        if isinstance(frame, PendingFrame):
            frame._again = again
            return frame
        return again(out) if frame is None else frame

    def _run_once(self, scene: Scene, st: RenderSettings, stages: list[Stage],
                  want_gbuffer: bool, want_shadow_maps: bool, mp: MotionPlan | None,
                  source: Scene | None, want_linear: bool, time_s: float | None,
                  out: np.ndarray | None, wait: bool) -> Frame | PendingFrame | None:
        """_run's frame, queued once; None where a counted pass did not fit (waited for)."""
        q = self.queue
        ss = st.supersample
        w, h = st.width * ss, st.height * ss
        n = w * h
        self._check_capacity(w, h, ss, bool(mp and (mp.velocity or mp.method)))
        by_name = {s.name: s for s in stages}
        events: dict[str, list] = {s.name: [] for s in stages}
        host_ms: dict[str, float] = {s.name: 0.0 for s in stages}

        # Everything the frame uploads goes first, before any kernel, in one copy (staged,
        # then flushed): a GPU driver may copy from ordinary host memory only once the queue
        # has reached the copy, so an upload between kernels would wait for them.
        self._staged = []
        nv, nt = self._geometry(scene)
        view = scene.camera.view()
        proj = scene.camera.projection(st.width / st.height)
        self._stage("xforms", self._xforms(scene, view))
        lights = active_lights(scene)
        t_now = np.float32(st.time if time_s is None else time_s)
        vdef, vins = self._vertex_shader(st)
        face_info, shadow_maps = self._shadow_plan(scene, st, stages, view)
        self._stage("lights", structs.pack_lights(lights, view, face_info))
        mats = structs.pack_materials([o.material for o in scene.objects])
        self._stage("materials", structs.pack_receive(mats, [o.receive_shadows
                                                              for o in scene.objects]))
        amb = _f4(scene.ambient)
        self._stage("projection", mat4(proj))
        if mp is not None and (mp.velocity or mp.method == "camera"):
            from .kernels import reprojection

            a = mp.start_scene or source.at(mp.exposure.start)
            e = mp.end_scene or source.at(mp.exposure.end)
            self._stage("reproject", reprojection(scene.camera, a.camera, e.camera,
                                                   st.width / st.height))
            if mp.velocity:
                vp_a, vp_e = proj @ a.camera.view(), proj @ e.camera.view()
                motions = np.zeros(max(1, len(scene.objects)), structs.OBJECT_MOTION)
                for i, (oa, oe) in enumerate(zip(a.objects, e.objects, strict=True)):
                    motions[i]["clip_start"] = (vp_a @ oa.model_matrix()).reshape(16)
                    motions[i]["clip_end"] = (vp_e @ oe.model_matrix()).reshape(16)
                self._stage("motions", motions)

        b = self._buffer
        self._flush_staged()
        self._checks = [] if self.device_counts else None
        if self._checks is not None:  # two totals a rasteriser pass
            b("count_stats", 16 * (len(shadow_maps) + 1))
        # the view's pass first: its larger kernels run while the host queues the shadow
        # passes' many small ones (the shadow passes keep their own records and ids)
        eye_pos, eye_nrm, clip = b("eye_pos", 16 * nv), b("eye_nrm", 16 * nv), b("clip", 16 * nv)
        if nv:
            k = self._kernel("vertex.cl", "transform_vertices", vdef, vins)
            events["vertex"].append(k(q, (nv,), None, b("positions", 0), b("normals", 0),
                                      b("vertex_obj", 0), b("xforms", 0), b("projection", 0),
                                      eye_pos, eye_nrm, clip, np.uint32(nv), t_now))
        setup, vis_id, nsetup = self._rasterize(clip, nt, w, h, st.cull, events, host_ms)
        self._shadow_passes(st, shadow_maps, nv, events, host_ms, t_now)
        pins = {"pixel_shader": st.pixel_shader} if st.pixel_shader else None

        color_mode, vcolor = 0, b("vcolor", 16)
        if "light" in by_name:
            s = by_name["light"]
            if st.shading == "gouraud" and nv:
                vcolor = b("vcolor", 16 * nv)
                k = self._kernel("shade.cl", "light_vertices", s.defines, pins)
                events["light"].append(k(q, (nv,), None, eye_pos, eye_nrm, b("vertex_obj", 0),
                                         b("materials", 0), b("lights", 0), amb,
                                         b("shadow_faces", 0), b("shadow_atlas", 0),
                                         np.uint32(nv), vcolor))
            elif nt:
                vcolor = b("vcolor", 16 * nt)
                k = self._kernel("shade.cl", "light_faces", s.defines, pins)
                events["light"].append(k(q, (nt,), None, b("tris", 0), eye_pos,
                                         b("materials", 0), b("lights", 0), amb,
                                         b("shadow_faces", 0), b("shadow_atlas", 0),
                                         np.uint32(nt), vcolor))
            color_mode = 1 if st.shading == "gouraud" else 2

        if "gbuffer" not in by_name:  # shades_directly(): no G-buffer, no resolve
            out_u8, after = self._output(3 * n, wait)
            k = self._kernel("shade.cl", "shade_visible", by_name["shade"].defines, pins)
            events["shade"].append(k(q, (n,), self._local(n), vis_id, setup, b("tris", 0),
                                     eye_pos, eye_nrm, b("materials", 0), b("lights", 0), amb,
                                     b("shadow_faces", 0), b("shadow_atlas", 0),
                                     _f4(st.background), np.int32(1 if st.srgb else 0),
                                     np.int32(w), out_u8, wait_for=after))
            return self._finish(st, stages, events, host_ms, out_u8, out, shadow_maps,
                                want_shadow_maps, wait=wait)

        gb_depth, gb_normal = b("gb_depth", 4 * n), b("gb_normal", 16 * n)
        gb_pos, gb_obj, color = b("gb_pos", 16 * n), b("gb_obj", 4 * n), b("color", 16 * n)
        gb_tri = b("gb_tri", 4 * n)
        k = self._kernel("gbuffer.cl", "build_gbuffer")
        events["gbuffer"].append(k(q, (n,), self._local(n), vis_id, setup, b("tris", 0),
                                   eye_pos, eye_nrm, vcolor, np.int32(color_mode), np.int32(w),
                                   gb_depth, gb_normal, gb_pos, gb_obj, gb_tri, color))
        if "shade" in by_name:
            k = self._kernel("shade.cl", "shade_pixels", by_name["shade"].defines, pins)
            events["shade"].append(k(q, (n,), self._local(n), gb_normal, gb_pos, gb_obj,
                                     b("materials", 0), b("lights", 0), amb,
                                     b("shadow_faces", 0), b("shadow_atlas", 0), np.int32(w),
                                     color))

        gb_vel = None
        final, composited = color, 0
        reproject = b("reproject", 0)
        if mp is not None and mp.velocity:
            cs, ce = b("clip_start", 16 * nv), b("clip_end", 16 * nv)
            ev = events["velocity"]
            if nv:
                k = self._kernel("velocity.cl", "motion_vertices")
                ev.append(k(q, (nv,), None, b("positions", 0), b("vertex_obj", 0),
                            b("motions", 0), cs, ce, np.uint32(nv)))
            gb_vel = b("gb_vel", 8 * n)
            k = self._kernel("velocity.cl", "build_velocity")
            ev.append(k(q, (n,), self._local(n), vis_id, setup, b("tris", 0), cs, ce, reproject,
                        np.int32(w), np.int32(h), np.float32(2 * max(w, h)), gb_vel))
        if mp is not None and mp.method == "velocity":
            tile = blur_tile(w, h)
            tx, ty = -(-w // tile), -(-h // tile)
            tmax, nmax = b("tile_max", 8 * tx * ty), b("neighbor_max", 8 * tx * ty)
            rows = b("tile_rows", 8 * tx * h)
            k = self._kernel("motion.cl", "tile_max_rows")
            events["tiles"].append(k(q, (tx * h,), None, gb_vel, np.int32(w), np.int32(h),
                                     np.int32(tile), np.int32(tx), rows))
            k = self._kernel("motion.cl", "tile_max")
            events["tiles"].append(k(q, (tx * ty,), None, rows, np.int32(h), np.int32(tile),
                                     np.int32(tx), tmax))
            k = self._kernel("motion.cl", "neighbor_max")
            events["tiles"].append(k(q, (tx * ty,), None, tmax, np.int32(tx), np.int32(ty),
                                     nmax))
            final, composited = b("blurred", 16 * n), 1
            packed, speed = b("packed", 16 * n), b("speed", 4 * n)
            k = self._kernel("motion.cl", "pack_samples")
            events["blur"].append(k(q, (n,), self._local(n), color, gb_obj, gb_pos, gb_vel,
                                    _f4(st.background), np.float32(2.0 * scene.camera.far),
                                    np.int32(tile), packed, speed))
            k = self._kernel("motion.cl", "reconstruct")
            events["blur"].append(k(q, (n,), self._local(n), packed, speed, nmax, np.int32(w),
                                    np.int32(h), np.int32(tile), np.int32(tx),
                                    np.int32(st.motion_blur), final))
        elif mp is not None and mp.method == "camera":
            final, composited = b("blurred", 16 * n), 1
            k = self._kernel("motion.cl", "camera_blur")
            events["blur"].append(k(q, (n,), self._local(n), color, gb_obj, gb_depth,
                                    _f4(st.background), reproject, np.int32(w), np.int32(h),
                                    np.int32(st.motion_blur),
                                    np.float32(2 * blur_tile(w, h)), final))

        no = st.width * st.height
        out_f, (out_u8, after) = b("out_f", 12 * no), self._output(3 * no, wait)
        k = self._kernel("resolve.cl", "resolve")
        events["resolve"].append(k(q, (no,), self._local(no), final, gb_obj, _f4(st.background),
                                   np.int32(composited), np.int32(ss),
                                   np.int32(1 if st.srgb else 0), np.int32(st.width), out_f,
                                   out_u8, wait_for=after))
        lin = (self._read(out_f, np.float32, 3 * no).reshape(st.height, st.width, 3)
               if want_linear else None)
        gbuf = None
        if want_gbuffer:
            gbuf = GBuffer(
                depth=self._read(gb_depth, np.float32, n).reshape(h, w),
                normal=self._read(gb_normal, np.float32, 4 * n).reshape(h, w, 4)[..., :3].copy(),
                position=self._read(gb_pos, np.float32, 4 * n).reshape(h, w, 4)[..., :3].copy(),
                object=self._read(gb_obj, np.int32, n).reshape(h, w),
                triangle=self._read(gb_tri, np.int32, n).reshape(h, w),
                color=self._read(color, np.float32, 4 * n).reshape(h, w, 4)[..., :3].copy(),
                velocity=None if gb_vel is None
                else self._read(gb_vel, np.float32, 2 * n).reshape(h, w, 2))
        return self._finish(st, stages, events, host_ms, out_u8, out, shadow_maps,
                            want_shadow_maps, lin, gbuf, wait)

    def _output(self, nbytes: int, wait: bool):
        """The buffer the frame's 8-bit image goes to and the events its kernel must wait
        for: with async_readback and no ``wait``, the two 'out_u8_<slot>' buffers in turn,
        each once the read of the frame before last from it is done; else 'out_u8'."""
        if wait or not self.async_readback:
            return self._buffer("out_u8", nbytes), None
        slot = self._read_slot = 1 - self._read_slot
        pending = self._read_events[slot]
        self._read_events[slot] = None
        return self._buffer(f"out_u8_{slot}", nbytes), [pending] if pending else None

    def _finish(self, st, stages, events, host_ms, out_u8, out, shadow_maps,
                want_shadow_maps, lin=None, gbuf=None, wait=True) -> Frame | PendingFrame:
        """Read the 8-bit image (into ``out`` if given), wait, and time the stages; without
        ``wait``, queue the read and return a PendingFrame."""
        img = out if out is not None else np.empty((st.height, st.width, 3), np.uint8)
        checks, self._checks = self._checks, None
        counts = None
        if checks and any(checks):  # the counted passes' totals, read as the image is
            need = 2 * len(checks)
            pool = self._stats_pool
            counts = next((a for a in pool if len(a) >= need), None)
            if counts is None:
                counts = self.host_array((max(need, 64),), np.uint64)
            else:
                pool.remove(counts)
            counts_ev = self._cl.enqueue_copy(self.queue, counts[:need],
                                              self._buffers["count_stats"], is_blocking=False)
        if not wait:
            q = self.queue
            if self.async_readback:  # on the read queue, once the image's kernel is done
                last = next(e[-1] for e in (events.get("resolve"), events.get("shade")) if e)
                if self._read_queue is None:
                    self._read_queue = self._cl.CommandQueue(self.ctx)
                q.flush()
                q = self._read_queue
                ev = self._cl.enqueue_copy(q, img, out_u8, is_blocking=False, wait_for=[last])
                self._read_events[self._read_slot] = ev
            else:
                ev = self._cl.enqueue_copy(q, img, out_u8, is_blocking=False)
            q.flush()  # under way now, not when the next frame waits
            pending = PendingFrame(self, img, ev, stages, events, host_ms)
            if counts is not None:
                pending._counts = (checks, counts, counts_ev)
            return pending
        self._cl.enqueue_copy(self.queue, img, out_u8)
        if counts is not None and self._checked_counts(checks, counts, counts_ev):
            return None
        self.queue.finish()
        _time_stages(stages, events, host_ms)
        maps = self._read_shadow_maps(shadow_maps) if want_shadow_maps else []
        return Frame(img, lin, stages, gbuf, maps)

    def _xforms(self, scene: Scene, view: np.ndarray, normals: bool = True) -> np.ndarray:
        """Per-object transforms for transform_vertices; without ``normals`` (shadow passes,
        which use positions alone) the normal matrices are left zero."""
        xf = np.zeros(max(1, len(scene.objects)), structs.OBJECT_XFORM)
        if not scene.objects:
            return xf
        # composed in float64: camera-relative, precise
        mv = view @ np.stack([o.model_matrix() for o in scene.objects])
        n = len(mv)
        xf["modelview"][:n] = mv.reshape(n, 16)
        if normals:  # gl_NormalMatrix: the inverse transpose of each upper 3x3
            nm = np.zeros((n, 4, 4))
            nm[:, :3, :3] = np.linalg.inv(mv[:, :3, :3]).transpose(0, 2, 1)
            nm[:, 3, 3] = 1.0
            xf["normal"][:n] = nm.reshape(n, 16)
        return xf

    @staticmethod
    def _vertex_shader(st: RenderSettings):
        """Defines and inserts for vertex.cl: the scene's vertex shader, if it has one."""
        if not st.vertex_shader:
            return None, None
        return {"USER_VERTEX_SHADER": 1}, {"vertex_shader": st.vertex_shader}

    def _shadow_plan(self, scene, st, stages, view):
        """The shadow stages' faces, their records and per-face transforms uploaded; returns
        the lights' face ranges for pack_lights and the faces (stage, face, first texel)."""
        b = self._buffer
        shadow_stages = [s for s in stages if s.name.startswith("shadow[")]
        if not shadow_stages:
            b("shadow_faces", 16), b("shadow_atlas", 16)
            return {}, []
        lights = active_lights(scene)
        filt = filter_of(st.shadow_filter)
        reach = filt.reach(st.shadow_radius)
        aspect = st.width / st.height
        inv_view = np.linalg.inv(view)
        bounds = scene_bounds(scene.objects)  # once for all the lights
        face_lists = [light_faces(scene, lights[s.light],
                                  lights[s.light].shadow_map_size or st.shadow_map_size,
                                  reach, aspect, bounds) for s in shadow_stages]
        rec, spans = structs.pack_shadow_faces(face_lists, inv_view)
        plan_faces, info = [], {}
        for s, faces, (first, count, off) in zip(shadow_stages, face_lists, spans, strict=True):
            info[s.light] = (first, count, structs.shadow_size_term(lights[s.light]))
            for f in faces:
                plan_faces.append((s, f, off))
                off += f.width * f.height
        offset = sum(f.width * f.height for faces in face_lists for f in faces)
        self._stage("shadow_faces", rec)
        if offset * 4 > self.memory_budget:
            raise DeviceError(f"shadow maps need {offset * 4 / 2**20:.0f} MiB, more than this "
                              f"device's budget of {self.memory_budget / 2**20:.0f} MiB")
        b("shadow_atlas", 4 * offset)
        for j, (_, f, _) in enumerate(plan_faces):
            self._stage(f"sm_xforms{j}", self._xforms(scene, f.view, normals=False))
            self._stage(f"sm_projection{j}", mat4(f.proj))
        return info, plan_faces

    def _shadow_passes(self, st, plan_faces, nv, events, host_ms, t_now=0.0):
        """Render the planned shadow faces' depth maps into the atlas."""
        b, q = self._buffer, self.queue
        atlas = b("shadow_atlas", 0)
        sm_pos, sm_nrm, sm_clip = (b(f"sm_{k}", 16 * nv) for k in ("eye_pos", "eye_nrm", "clip"))
        for j, (s, f, off) in enumerate(plan_faces):
            ev = events[s.name]
            if nv and self._ncasters:
                k = self._kernel("vertex.cl", "transform_vertices", *self._vertex_shader(st))
                ev.append(k(q, (nv,), None, b("positions", 0), b("normals", 0),
                            b("vertex_obj", 0), b(f"sm_xforms{j}", 0),
                            b(f"sm_projection{j}", 0), sm_pos, sm_nrm, sm_clip,
                            np.uint32(nv), np.float32(t_now)))
            npix = f.width * f.height
            view = self._atlas_view(atlas, off, npix)  # the map's place in the atlas
            self._rasterize(sm_clip, self._ncasters if nv else 0, f.width, f.height, "none",
                            events, host_ms, "caster_tris", s.name, depth_only=True,
                            depth_out=view)
            if view is None:  # not aligned for a sub-buffer: rendered, then copied there
                k = self._kernel("raster.cl", "place_map")
                depth = self._buffers[_pass_buffer("vis_depth", True)]
                ev.append(k(q, (npix,), None, depth, atlas, np.uint32(off), np.uint32(npix)))

    def _atlas_view(self, atlas, off: int, npix: int):
        """A sub-buffer of the atlas for the map at texel ``off``, so the fine raster writes
        its depth in place (no copy); None where the offset is not aligned as the device
        needs (CL_DEVICE_MEM_BASE_ADDR_ALIGN) or views are off (``_atlas_views`` None)."""
        if self._atlas_views is None or (4 * off * 8) % self.device.mem_base_addr_align:
            return None
        if self._atlas_views.get("atlas") is not atlas:  # a new atlas: the old views go
            self._drop_atlas_views()
            self._atlas_views = {"atlas": atlas}
        view = self._atlas_views.get((off, npix))
        if view is None:
            view = self._atlas_views[(off, npix)] = atlas.get_sub_region(4 * off, 4 * npix)
        return view

    def _drop_atlas_views(self) -> None:
        """Release the atlas's sub-buffers (before the atlas itself, see __init__)."""
        for key, view in (self._atlas_views or {}).items():
            if key != "atlas":
                view.release()
        if self._atlas_views is not None:
            self._atlas_views = {}

    def __del__(self) -> None:
        try:
            self._drop_atlas_views()
        except Exception:  # noqa: BLE001  (interpreter shutdown: nothing left to release)
            pass

    def _read_shadow_maps(self, plan_faces) -> list[ShadowMap]:
        out: dict[int, list] = {}
        atlas = self._buffers["shadow_atlas"]
        for s, f, off in plan_faces:
            depth = np.empty(f.width * f.height, np.float32)
            self._cl.enqueue_copy(self.queue, depth, atlas, src_offset=4 * off)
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
