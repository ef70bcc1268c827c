"""Named device buffers, kept between frames and grown only when a frame needs more, and the
one copy that brings a frame's constants to the device."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import DeviceError


class BufferPool:
    """Device buffers by name.  ``get(name, nbytes)`` returns the buffer, grown (a new one)
    when it is smaller than asked, so a renderer renders any number of frames without its
    memory growing.  ``on_release`` callbacks run before a buffer is replaced (views into it
    go first)."""

    def __init__(self, gpu, keep_outgrown: bool = False) -> None:
        self.gpu = gpu
        self._buffers: dict = {}
        #: buffers a frame outgrew, kept alive instead of freed (see DeviceProfile)
        self._outgrown: list | None = [] if keep_outgrown else None
        self.on_release: list[Callable] = []

    def get(self, name: str, nbytes: int = 0):
        """The buffer ``name`` of at least ``nbytes`` bytes (16 at least)."""
        nbytes = max(int(nbytes), 16)
        buf = self._buffers.get(name)
        if buf is not None and buf.size >= nbytes:
            return buf
        cl = self.gpu.cl
        if nbytes > self.gpu.max_mem_alloc_size:
            limit = self.gpu.max_mem_alloc_size / 2**20
            raise DeviceError(f"buffer '{name}' needs {nbytes / 2**20:.0f} MiB, more than the "
                              f"device's largest allocation ({limit:.0f} MiB); "
                              "render smaller or with less supersampling")
        if buf is not None:
            for hook in self.on_release:
                hook(buf)
            if self._outgrown is None:
                buf.release()
            else:
                self._outgrown.append(buf)
        try:
            buf = cl.Buffer(self.gpu.ctx, cl.mem_flags.READ_WRITE, nbytes)
        except cl.Error as exc:
            raise DeviceError(f"cannot allocate {nbytes / 2**20:.0f} MiB for '{name}': "
                              f"{exc}") from None
        self._buffers[name] = buf
        return buf

    def __getitem__(self, name: str):
        return self._buffers[name]

    def upload(self, name: str, array: np.ndarray):
        """Copy ``array`` into the buffer ``name`` without waiting (pyopencl keeps the array
        alive until the copy is done; the queue is in order, so kernels see it)."""
        a = np.ascontiguousarray(array)
        buf = self.get(name, a.nbytes)
        if a.nbytes:
            self.gpu.cl.enqueue_copy(self.gpu.queue, buf, a, is_blocking=False)
        return buf

    def read(self, buf, dtype, count: int) -> np.ndarray:
        """``count`` elements of ``dtype`` from ``buf``, waited for."""
        out = np.empty(count, dtype)
        if count:
            self.gpu.cl.enqueue_copy(self.gpu.queue, out, buf)
        return out

    def flush(self, staged: list[tuple[str, np.ndarray]]) -> None:
        """One host-to-device copy of every staged array, then device-side copies into their
        buffers: a GPU driver spends 50-100 us on each copy from host memory, and a frame
        has a dozen small ones.  Each buffer was allocated when its array was staged."""
        offsets, total = [], 0
        for _, a in staged:
            offsets.append(total)
            total += -(-a.nbytes // 256) * 256
        if not total:
            return
        host = np.empty(total, np.uint8)
        for (_, a), off in zip(staged, offsets, strict=True):
            host[off:off + a.nbytes] = a.reshape(-1).view(np.uint8)
        cl, q = self.gpu.cl, self.gpu.queue
        src = self.get("frame_constants", total)
        cl.enqueue_copy(q, src, host, is_blocking=False)
        for (name, a), off in zip(staged, offsets, strict=True):
            if a.nbytes:
                cl.enqueue_copy(q, self._buffers[name], src, byte_count=a.nbytes,
                                src_offset=off)
