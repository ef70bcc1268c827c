"""One OpenCL device opened: its context, queues, programs and kernels, and host arrays."""

from __future__ import annotations

import weakref

import numpy as np

from ..errors import DeviceError
from ..paths import kernel_dir
from .device import pick_device
from .programs import ProgramCache, fingerprint, scalar_arg_dtypes


class GpuContext:
    """An OpenCL context on one device with a profiling queue, a second queue for
    read-backs (made on first use), and the kernels built for it, each built once.
    ``profiling = False`` swaps the queues for ones without profiling (a launch costs
    NVIDIA's driver about 5 us more on a profiling queue, measured on an H100)."""

    def __init__(self, device: str | int | None = None) -> None:
        import pyopencl as cl

        self.cl = cl
        self.entry = pick_device(device)
        self.device = self.entry.device
        try:
            self.ctx = cl.Context([self.device])
            self.queue = cl.CommandQueue(
                self.ctx, properties=cl.command_queue_properties.PROFILING_ENABLE)
        except cl.Error as exc:
            raise DeviceError(f"cannot open {self.entry.label}: {exc}") from None
        self.programs = ProgramCache(self.ctx)
        # the device's limits, read once (each query is a driver call)
        d = self.device
        self.max_work_group_size = d.max_work_group_size
        self.max_mem_alloc_size = d.max_mem_alloc_size
        self.mem_base_addr_align = d.mem_base_addr_align
        self._kernels: dict = {}
        self._recent: dict = {}  # (file, entry, id(defines)): (a copy of defines, kernel)
        self._group_limits: dict = {}  # id(kernel): its largest power-of-two work-group
        self._read_queue = None
        self._profiling = True
        self._pinned: list = []  # (weak reference, address, bytes) of host_array()s

    @property
    def profiling(self) -> bool:
        """Whether the queues profile their commands (events then have device times)."""
        return self._profiling

    @profiling.setter
    def profiling(self, on: bool) -> None:
        on = bool(on)
        if on == self._profiling:
            return
        cl = self.cl
        for q in (self.queue, self._read_queue):
            if q is not None:
                q.finish()
        self.queue = cl.CommandQueue(
            self.ctx, properties=cl.command_queue_properties.PROFILING_ENABLE if on else 0)
        self._read_queue, self._profiling = None, on

    @property
    def read_queue(self):
        """A second, in-order queue for image read-backs (profiled: a frame says how long
        its image took to arrive)."""
        if self._read_queue is None:
            props = self.cl.command_queue_properties.PROFILING_ENABLE if self._profiling else 0
            self._read_queue = self.cl.CommandQueue(self.ctx, properties=props)
        return self._read_queue

    def kernel(self, name: str, entry: str, defines: dict | None = None,
               inserts: dict | None = None):
        """The kernel ``entry`` of kernels/``name`` built with ``defines`` (and a user's
        shader files ``inserts``), built once per context; its scalar argument types are
        set from the source, so a launch packs its scalars directly."""
        # (a frame fetches some 80 kernels: first by the defines dict's identity, checked
        # by equality, which costs less than the sorted key it stands for)
        fast = None if inserts else (name, entry, id(defines))
        if fast is not None:
            hit = self._recent.get(fast)
            if hit is not None and hit[0] == defines:
                return hit[1]
        key = (name, entry, tuple(sorted(defines.items())) if defines else (),
               fingerprint(inserts) if inserts else ())
        k = self._kernels.get(key)
        if k is None:
            k = self.cl.Kernel(self.programs.get(name, defines, inserts), entry)
            dtypes = scalar_arg_dtypes((kernel_dir() / name).read_text(), entry)
            if dtypes is not None:
                k.set_scalar_arg_dtypes(dtypes)
            self._kernels[key] = k
        if fast is not None:
            if len(self._recent) > 4096:  # (ids of dicts long gone)
                self._recent.clear()
            self._recent[fast] = (None if defines is None else dict(defines), k)
        return k

    def group_limit(self, name: str, entry: str, defines: dict | None = None,
                    inserts: dict | None = None) -> int:
        """The largest power-of-two work-group the kernel can run with on this device
        (CL_KERNEL_WORK_GROUP_SIZE, at most the device's), asked once per kernel."""
        return self.kernel_limit(self.kernel(name, entry, defines, inserts))

    def kernel_limit(self, k) -> int:
        """group_limit() of a kernel from kernel()."""
        limit = self._group_limits.get(id(k))  # (kernels live as long as the context)
        if limit is None:
            n = min(k.get_work_group_info(self.cl.kernel_work_group_info.WORK_GROUP_SIZE,
                                          self.device), self.max_work_group_size)
            limit = self._group_limits[id(k)] = 1 << (max(int(n), 1).bit_length() - 1)
        return limit

    def built_entries(self) -> set[str]:
        """The kernel entry points built so far (what ran, for the Oclgrind checks)."""
        return {key[1] for key in self._kernels}

    def host_array(self, shape, dtype=np.uint8) -> np.ndarray:
        """A numpy array in host memory the device copies into directly (ALLOC_HOST_PTR,
        mapped: page-locked on GPU drivers); valid while the array lives."""
        cl = self.cl
        shape = tuple(int(v) for v in np.atleast_1d(shape))
        nbytes = int(np.prod(shape)) * np.dtype(dtype).itemsize
        buf = cl.Buffer(self.ctx, cl.mem_flags.READ_WRITE | cl.mem_flags.ALLOC_HOST_PTR,
                        max(nbytes, 1))
        arr, _ = cl.enqueue_map_buffer(self.queue, buf, cl.map_flags.READ | cl.map_flags.WRITE,
                                       0, shape, dtype, is_blocking=True)
        self._pinned = [(ref, a, n) for ref, a, n in self._pinned if ref() is not None]
        self._pinned.append((weakref.ref(arr), arr.__array_interface__["data"][0], nbytes))
        return arr

    def page_locked(self, a: np.ndarray) -> bool:
        """Whether ``a`` lies in an array host_array() made (and that is still alive)."""
        at = a.__array_interface__["data"][0]
        return any(ref() is not None and start <= at and at + a.nbytes <= start + n
                   for ref, start, n in self._pinned)
