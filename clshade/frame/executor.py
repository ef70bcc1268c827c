"""Runs a plan: a frame's passes prepared, their uploads flushed, encoded, the image read.

``submit`` queues one frame; ``complete`` waits for it and, where a counted rasteriser pass
did not fit, renders it again (the one grow-and-render-again loop); ``render`` does both,
or returns a PendingFrame for a frame queued ahead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DeviceError
from .context import FrameContext
from .graph import head_groups
from .results import Frame, GBuffer, PendingFrame


@dataclass
class FrameSpec:
    """What a frame renders: the still scene at the frame's time, the scene with its motion,
    the settings, the motion plan, the time the geometry is at, the outputs asked for
    (clshade.frame.resources.OUTPUTS) and the array the image goes into (None: a new one)."""

    scene: object
    source: object
    settings: object
    motion: object
    time_s: float | None
    outputs: frozenset
    out: np.ndarray | None = None


@dataclass(eq=False)
class Submitted:
    """A frame on the device: its context, the host image and the reads still in flight."""

    spec: FrameSpec
    plan: list
    fc: FrameContext
    image: np.ndarray
    image_event: object
    totals: tuple | None
    read_event: object = None  # the image's copy, or its bands' copies (also once waited for)

    def readback_ms(self) -> float:
        """How long the image's copy to the host took on the device's clock (0 unknown)."""
        if not self.fc.profiled:  # (asking an unprofiled event raises, slowly)
            return 0.0
        evs = self.read_event if isinstance(self.read_event, list) else [self.read_event]
        try:
            return sum((e.profile.end - e.profile.start) * 1e-6 for e in evs if e is not None)
        except Exception:  # noqa: BLE001  (a queue without profiling)
            return 0.0

    def arrived(self) -> bool:
        from pyopencl import command_execution_status as status

        events = [e for e in (self.image_event, self.totals and self.totals[1]) if e]
        return all(e.command_execution_status == status.COMPLETE for e in events)


#: the most rasteriser passes a frame runs: the view and six faces for each light
MAX_RASTER_PASSES = 1 + 6 * 32


def banded_tail(group: list, spec, profile) -> int:
    """Where the passes start that ``group`` ends with and that are encoded a band of rows
    at a time (Pass.banded, the last writing the 8-bit image): the image's read then
    overlaps the rendering of its later bands (DeviceProfile.read_bands).  len(group)
    where there are none, or the frame reads more than the image.  (The executor bands
    only reads into page-locked arrays, host_array()'s: into ordinary memory a driver
    stages each copy through its own.)"""
    if (profile.read_bands < 2 or spec.outputs - {"shadow_maps"} != {"image"}
            or spec.settings.width * spec.settings.height < 2 * profile.read_band_pixels
            or not group
            or "out_u8" not in group[-1].writes):
        return len(group)
    start = len(group)
    while start > 0 and group[start - 1].banded:
        start -= 1
    return start


def frame_bytes(w: int, h: int, ss: int, motion: bool) -> int:
    """Device memory a frame's buffers take: per sample the visibility depth and id, the
    G-buffer's depth, normal, position, object, triangle and colour (and velocity and the
    blurred colour); per output pixel the float and 8-bit results."""
    per = 8 + 4 + 16 + 16 + 4 + 4 + 16 + (44 if motion else 0)
    return w * h * per + (w // ss) * (h // ss) * 20


class Executor:
    """Runs plans on one device (a renderer's GpuContext, BufferPool, Geometry and
    Rasterizer); ``readers`` read extra outputs (e.g. 'shadow_maps') from a finished
    frame's context."""

    def __init__(self, gpu, pool, geometry, rasterizer, profile, memory_budget,
                 readers: dict | None = None) -> None:
        self.gpu, self.pool, self.geometry, self.rasterizer = gpu, pool, geometry, rasterizer
        self._profile, self._budget = profile, memory_budget  # callables: current values
        self.readers = readers or {}
        self.stages: list = []
        self._read_slot = 0
        self._read_events: list = [None, None]  # each output slot's copy still in flight

    def render(self, spec: FrameSpec, plan: list, wait: bool = True) -> Frame | PendingFrame:
        """Render ``plan`` for ``spec``: the Frame, or without ``wait`` a PendingFrame."""
        job = self.submit(spec, plan, wait, spec.out)
        if not wait:
            return PendingFrame(self, job, job.image, plan)
        frame = self.complete(job)
        self.stages = plan
        return frame

    # ------------------------------------------------------------------ one frame

    def submit(self, spec: FrameSpec, plan: list, wait: bool, out) -> Submitted:
        """Queue every pass of ``plan`` and the image's read (into ``out`` if given)."""
        st, profile = spec.settings, self._profile()
        ss = st.supersample
        moving = any(p.name in ("velocity", "blur") for p in plan)
        need = frame_bytes(st.width * ss, st.height * ss, ss, moving)
        if need > self._budget():
            raise DeviceError(
                f"a {st.width}x{st.height} image with {ss}x{ss} supersampling needs "
                f"{need / 2**20:.0f} MiB of frame buffers, more than this device's budget of "
                f"{self._budget() / 2**20:.0f} MiB; render smaller or with less supersampling")
        fc = FrameContext(self.gpu, self.pool, profile, spec, self.rasterizer,
                          self.geometry.upload(spec.scene))
        fc.textures = self.geometry.textures
        fc.layout = self.geometry
        target = []  # (one buffer for all of a frame's bands)
        fc.image_target = lambda nbytes: target[0] if target else target.append(
            self._target(nbytes, wait, profile)) or target[0]
        fc.plan = plan
        fc.memory_budget = self._budget()
        fc.checks = [] if profile.device_counts else None
        if fc.checks is not None:  # two totals a rasteriser pass, room for the most a frame has
            self.pool.get("count_stats", 16 * MAX_RASTER_PASSES)
        # what a frame's passes upload goes before their kernels, in one copy; with
        # early_head, a copy a group (graph.head_groups: the view's rasteriser, the G-buffer,
        # the shadow maps and shading, the rest), the device starting on each group while
        # the host prepares the next
        groups = head_groups(plan) if profile.early_head else [plan]
        end = 0
        for k, group in enumerate(groups):
            fc.staged = []
            for p in group:
                fc.enter(p)
                p.prepare(fc)
            end = self.pool.flush(fc.staged, views=profile.constant_views, base=end)
            tail = (banded_tail(group, spec, profile)
                    if k + 1 == len(groups) and out is not None and self.gpu.page_locked(out)
                    else len(group))
            for p in group[:tail]:
                fc.enter(p)
                p.encode(fc)
            rows = st.height
            bands = max(1, min(profile.read_bands, rows,
                               st.width * rows // profile.read_band_pixels))
            for b in range(bands if tail < len(group) else 0):
                # the image's read of a band starts while the next band renders
                fc.band = (b, rows * b // bands, rows * (b + 1) // bands)
                for p in group[tail:]:
                    fc.enter(p)
                    p.encode(fc)
            fc.band = None
            if k + 1 < len(groups):
                self.gpu.queue.flush()  # under way while the host prepares the rest
        if fc.checks is not None and fc.raster_passes > MAX_RASTER_PASSES:
            raise AssertionError(f"{fc.raster_passes} rasteriser passes, more than "
                                 f"MAX_RASTER_PASSES ({MAX_RASTER_PASSES})")
        return self._queue_read(spec, plan, fc, wait, out, profile)

    def _target(self, nbytes: int, wait: bool, profile):
        """The buffer a frame's 8-bit image goes to and the events its kernel must wait for:
        with async_readback and no ``wait``, 'out_u8_0' and 'out_u8_1' in turn, each once
        the read of the frame before last from it is done; else 'out_u8'."""
        if wait or not profile.async_readback:
            return self.pool.get("out_u8", nbytes), None
        slot = self._read_slot = 1 - self._read_slot
        pending = self._read_events[slot]
        self._read_events[slot] = None
        return self.pool.get(f"out_u8_{slot}", nbytes), [pending] if pending else None

    def _queue_read(self, spec, plan, fc, wait, out, profile) -> Submitted:
        st, cl = spec.settings, self.gpu.cl
        img = out if out is not None else np.empty((st.height, st.width, 3), np.uint8)
        totals = self.rasterizer.read_totals(self.gpu, self.pool, fc.checks)
        buf, last = fc.image
        if fc.image_bands:
            return self._read_bands(spec, plan, fc, wait, img, totals, profile)
        if wait:
            ev = cl.enqueue_copy(self.gpu.queue, img, buf)
            return Submitted(spec, plan, fc, img, None, totals, ev)
        q = self.gpu.queue
        if profile.async_readback:  # on the read queue, once the image's kernel is done
            q.flush()
            q = self.gpu.read_queue
            ev = cl.enqueue_copy(q, img, buf, is_blocking=False, wait_for=[last])
            self._read_events[self._read_slot] = ev
        else:
            ev = cl.enqueue_copy(q, img, buf, is_blocking=False)
        q.flush()  # under way now, not when the next frame waits
        return Submitted(spec, plan, fc, img, ev, totals, ev)

    def _read_bands(self, spec, plan, fc, wait, img, totals, profile) -> Submitted:
        """The image's bands read as each is written, on the read queue (in order there:
        its last copy done, all are)."""
        cl, w = self.gpu.cl, spec.settings.width
        self.gpu.queue.flush()
        q = self.gpu.read_queue if profile.async_readback else self.gpu.queue
        flat, copies = img.reshape(-1), []
        for y0, y1, buf, ev in fc.image_bands:
            a, b = 3 * w * y0, 3 * w * y1
            copies.append(cl.enqueue_copy(q, flat[a:b], buf, src_offset=a, is_blocking=False,
                                          wait_for=[ev]))
        q.flush()
        last = copies[-1]
        if wait:
            last.wait()
            return Submitted(spec, plan, fc, img, None, totals, copies)
        if profile.async_readback:
            self._read_events[self._read_slot] = last
        return Submitted(spec, plan, fc, img, last, totals, copies)

    def complete(self, job: Submitted) -> Frame:
        """Wait for a submitted frame and read what it was asked for.  Where a counted pass
        did not fit, the frame is rendered again, waited for, into the same image (that
        pass now sized from read-backs)."""
        while True:
            if job.image_event is not None:
                job.image_event.wait()
            if job.totals is None or not self.rasterizer.overflowed(job.fc.checks, job.totals):
                break
            job = self.submit(job.spec, job.plan, True, job.image)
        fc, outputs = job.fc, job.spec.outputs
        lin = self._linear(fc) if "linear" in outputs else None
        gbuf = self._gbuffer(fc) if outputs & {"gbuffer", "velocity"} else None
        if job.image_event is None:  # a frame waited for: everything it queued is done
            self.gpu.queue.finish()
        # (a frame queued ahead is not: the next frame may be on the queue already, and its
        # image's event follows every kernel of this frame on the in-order queue)
        fc.time_passes_later(job.plan)
        extra = {k: read(fc) for k, read in self.readers.items() if k in outputs}
        self.stages = job.plan
        return Frame(job.image, lin, job.plan, gbuf, extra.get("shadow_maps", []), fc.log,
                     job.readback_ms())

    # ------------------------------------------------------------------ read-backs

    def _linear(self, fc) -> np.ndarray:
        st = fc.settings
        no = st.width * st.height
        return self.pool.read(self.pool["out_f"], np.float32, 3 * no).reshape(
            st.height, st.width, 3)

    def _gbuffer(self, fc) -> GBuffer:
        p, n, h, w = self.pool, fc.n, fc.h, fc.w

        def read(name, dtype, k, shape):
            return p.read(p[name], dtype, k * n).reshape(shape)

        vel = (read("gb_vel", np.float32, 2, (h, w, 2))
               if any(q.name == "velocity" for q in fc.plan) else None)
        return GBuffer(
            depth=read("gb_depth", np.float32, 1, (h, w)),
            normal=read("gb_normal", np.float32, 4, (h, w, 4))[..., :3].copy(),
            position=read("gb_pos", np.float32, 4, (h, w, 4))[..., :3].copy(),
            object=read("gb_obj", np.int32, 1, (h, w)),
            triangle=read("gb_tri", np.int32, 1, (h, w)),
            color=read("color", np.float32, 4, (h, w, 4))[..., :3].copy(),
            velocity=vel)
