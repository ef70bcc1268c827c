"""What lives one frame: the kernels it queued (events, host time, a log), its staged
uploads, its counted passes' checks, and the scene and settings it renders."""

from __future__ import annotations

import contextlib
import time

import numpy as np

from .resources import RESOURCES


class Encoder:
    """Queues kernels on a renderer's device for one frame (or one rasterize() call), and
    keeps, per pass, their events, the host's time and a log of what was launched.

    ``current`` names the pass being encoded; everything launched is charged to it."""

    def __init__(self, gpu, pool, profile) -> None:
        self.gpu, self.pool, self.profile = gpu, pool, profile
        self.current = ""
        self._events: list = []
        self.events: dict[str, list] = {}
        self.host_ms: dict[str, float] = {}
        #: (pass, kernel file, entry point, defines or None) of every launch, in order
        self.log: list[tuple[str, str, str, tuple]] = []
        #: the counted rasteriser passes' checks (None: every pass reads its counts back)
        self.checks: list | None = None
        #: whether the queues profiled what this frame queued (Renderer.pass_times)
        self.profiled = gpu.profiling

    def begin(self, name: str) -> None:
        self.current = name
        self._events = self.events.setdefault(name, [])
        self.host_ms.setdefault(name, 0.0)

    def launch(self, file: str, entry: str, global_size, local_size, *args,
               defines: dict | None = None, inserts: dict | None = None, wait_for=None,
               offset=None, kernel=None):
        """Queue kernel ``entry`` of kernels/``file`` (from global id ``offset``, where
        given); its event is the current pass's.  ``kernel``: that kernel, where the caller
        fetched it already."""
        k = self.gpu.kernel(file, entry, defines, inserts) if kernel is None else kernel
        if wait_for is None and offset is None:  # (on the host's critical path: no keywords)
            ev = k(self.gpu.queue, global_size, local_size, *args)
        else:
            ev = k(self.gpu.queue, global_size, local_size, *args, wait_for=wait_for,
                   global_offset=offset)
        self._events.append(ev)
        self.log.append((self.current, file, entry, defines))
        return ev

    def launch_items(self, file: str, entry: str, n: int, *args, defines: dict | None = None,
                     inserts: dict | None = None):
        """Queue a 1-D kernel over ``n`` items that returns for ids at or past its count:
        in work-groups of DeviceProfile.item_group, the global size rounded up to one, where
        the profile has one (a GPU driver left to choose must take a divisor of ``n``, one
        work-item for a prime), else over exactly ``n`` with the driver's local size."""
        g = self.profile.item_group
        k = self.gpu.kernel(file, entry, defines, inserts)
        if g:  # (no larger than the kernel allows: a register-heavy kernel may take fewer)
            g = min(g, self.gpu.kernel_limit(k))
        if g:
            return self.launch(file, entry, (-(-n // g) * g,), (g,), *args, defines=defines,
                               inserts=inserts, kernel=k)
        return self.launch(file, entry, (n,), None, *args, defines=defines, inserts=inserts,
                           kernel=k)

    def copy(self, dst, src, byte_count: int):
        """A device-side copy, charged to the current pass."""
        ev = self.gpu.cl.enqueue_copy(self.gpu.queue, dst, src, byte_count=byte_count)
        self._events.append(ev)
        return ev

    def local(self, n: int):
        """The local size for a launch over ``n`` items (the profile's work group)."""
        return self.profile.local(n, self.gpu.max_work_group_size)

    @contextlib.contextmanager
    def host(self):
        """Time host work (e.g. a prefix sum on the CPU) into the current pass."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.host_ms[self.current] += (time.perf_counter() - t0) * 1e3

    def time_passes(self, passes, profiled: bool | None = None) -> None:
        """Set each pass's ms: its kernels' device time (profiling events) plus host time
        (the host time alone where the queues did not profile: Renderer.pass_times off)."""
        profiled = self.profiled if profiled is None else profiled
        for p in passes:
            p.ms = self.host_ms.get(p.name, 0.0) + (sum(
                (e.profile.end - e.profile.start) * 1e-6 for e in self.events.get(p.name, ()))
                if profiled else 0.0)

    def time_passes_later(self, passes) -> None:
        """time_passes() when the first of ``passes`` is asked its ms: reading some 80
        profiling events costs a GPU frame's host a few tenths of a millisecond, which a
        frame that nobody times should not wait for."""
        passes, profiled = list(passes), self.profiled
        for p in passes:
            p.time_later(lambda: self.time_passes(passes, profiled))


class FrameContext(Encoder):
    """One frame being encoded: the still scene at the frame's time (``scene``), the scene
    with its motion (``source``), the settings, the motion plan and the sizes; staged
    uploads; and ``shared``, where passes leave what later passes of the frame use."""

    def __init__(self, gpu, pool, profile, spec, rasterizer, geometry) -> None:
        super().__init__(gpu, pool, profile)
        st = spec.settings
        self.spec, self.scene, self.source = spec, spec.scene, spec.source
        self.settings, self.motion = st, spec.motion
        self.rasterizer = rasterizer
        self.ss = st.supersample
        self.w, self.h = st.width * self.ss, st.height * self.ss
        self.n = self.w * self.h
        self.nv, self.nt, self.ncasters = geometry
        self.t_now = np.float32(st.time if spec.time_s is None else spec.time_s)
        self.view = self.scene.camera.view()
        self.proj = self.scene.camera.projection(st.width / st.height)
        self.staged: list[tuple[str, np.ndarray]] = []
        self.shared: dict = {}
        self.image = None  # (buffer, event): the 8-bit image and the kernel that wrote it
        self.plan: list = []
        self.raster_passes = 0  # rasteriser passes the frame runs (for their totals)
        #: image_target(nbytes) -> (buffer, events to wait for): where the pass writing the
        #: 8-bit image writes it (the executor sets it: one buffer, or two in turn)
        self.image_target = None
        self.memory_budget = 0  # bytes the frame's buffers may take (the executor sets it)
        self.textures: list = []  # the scene's distinct textures as uploaded (Geometry)
        self.layout = None  # the Geometry: each object's bounds and triangle ranges
        #: (index, first row, end row) of the output rows being encoded, or None: all of
        #: them (the executor encodes a frame's banded tail a band at a time)
        self.band: tuple[int, int, int] | None = None
        #: the image's bands as the pass writing it left them: (first row, end row, buffer,
        #: event), in order (empty: one image, fc.image)
        self.image_bands: list = []
        self._pass = None

    def enter(self, p) -> None:
        self._pass = p
        self.begin(p.name)

    def rows(self, per_row: int, scale: int = 1):
        """(global offset, global size) of a launch of one item per element of the current
        band's rows, ``per_row`` elements a row, ``scale`` rows of them an output row (the
        supersampling, for per-sample kernels); the whole grid without a band."""
        h = self.settings.height
        y0, y1 = (0, h) if self.band is None else self.band[1:]
        return (y0 * scale * per_row,), ((y1 - y0) * scale * per_row,)

    def set_image(self, buf, event) -> None:
        """The pass writing the 8-bit image wrote (the current band of) it with ``event``."""
        self.image = (buf, event)
        if self.band is not None:
            self.image_bands.append((self.band[1], self.band[2], buf, event))

    def check(self, name: str) -> None:
        """Fail unless the current pass declared the frame resource ``name``."""
        p = self._pass
        if p is not None and name not in p.declared:
            raise AssertionError(f"pass {p.name} uses '{name}' without declaring it")
        if name not in RESOURCES:
            raise AssertionError(f"'{name}' is not a frame resource (frame/resources.py)")

    def buf(self, name: str, nbytes: int = 0):
        """The frame buffer ``name`` (at least ``nbytes``); the current pass must have
        declared it in its reads, writes or uploads."""
        p = self._pass
        if (p is not None and name not in p.declared) or name not in RESOURCES:
            self.check(name)  # raises, saying which
        return self.pool.get(name, nbytes)

    def stage(self, name: str, array: np.ndarray) -> None:
        """Queue ``array`` for the buffer ``name``: all of a frame's constants reach the
        device in one copy before its first kernel (an upload between kernels waits for
        them on a GPU driver, from ordinary or page-locked memory: measured on an H100).
        The buffer is the pool's once flushed (a view of one buffer): ask for it by name
        (``buf``) when encoding, never keep one from before the flush."""
        a = np.ascontiguousarray(array)
        self.staged.append((name, a))
        self.pool.get(name, a.nbytes)  # (a buffer of the size until the flush places it)

    def model_matrices(self) -> np.ndarray | None:
        """The frame's objects' model matrices, stacked once for every pass that reads them
        (the vertex passes, the host's clip test; None: no object)."""
        objects = self.scene.objects
        return self.once("model_matrices", lambda: stack_models(objects) if objects else None)

    def once(self, key: str, make):
        """``make()``, computed once a frame (e.g. the shadow atlas's layout for every
        shadow pass and the lights that read it)."""
        if key not in self.shared:
            self.shared[key] = make()
        return self.shared[key]


def stack_models(objects) -> np.ndarray:
    """(n, 4, 4) model matrices of ``objects``."""
    return np.stack([o.model_matrix() for o in objects])
