"""Named device buffers, kept between frames and grown only when a frame needs more, and the
one copy that brings a frame's constants to the device."""

from __future__ import annotations

import weakref

import numpy as np

from ..errors import DeviceError


class BufferPool:
    """Device buffers by name.  ``get(name, nbytes)`` returns the buffer, grown (a new one)
    when it is smaller than asked, so a renderer renders any number of frames without its
    memory growing."""

    def __init__(self, gpu, keep_outgrown: bool = False) -> None:
        self.gpu = gpu
        self._buffers: dict = {}
        #: each buffer's size in bytes, by name (asking a buffer its size is a driver call)
        self._sizes: dict = {}
        #: buffers a frame outgrew, kept alive instead of freed (see DeviceProfile)
        self._outgrown: list | None = [] if keep_outgrown else None
        #: flush()'s layout of the frame's constants and the sub-buffers it made for them,
        #: by (offset, size)
        self._constants_key: tuple = ()
        self._constants_views: dict = {}
        self._constants_parent = None
        self._retired: list = []  # outgrown constant buffers, kept while views may use them
        self._view_ids: set = set()
        #: every view and constant buffer, released in that order when the pool goes, before
        #: the context can (NVIDIA's driver crashed releasing sub-buffers in the garbage
        #: collector's order)
        self._owned: list = []
        weakref.finalize(self, _release_all, self._owned)
        #: what kernels keep between launches beside their buffers (e.g. scan epochs)
        self.state: dict = {}

    def get(self, name: str, nbytes: int = 0):
        """The buffer ``name`` of at least ``nbytes`` bytes (16 at least)."""
        if self._sizes.get(name, -1) >= nbytes:  # (a frame asks some 150 times)
            return self._buffers[name]
        nbytes = max(int(nbytes), 16)
        buf = self._buffers.get(name)
        cl = self.gpu.cl
        if nbytes > self.gpu.max_mem_alloc_size:
            limit = self.gpu.max_mem_alloc_size / 2**20
            raise DeviceError(f"buffer '{name}' needs {nbytes / 2**20:.0f} MiB, more than the "
                              f"device's largest allocation ({limit:.0f} MiB); "
                              "render smaller or with less supersampling")
        if buf is not None and id(buf) in self._view_ids:
            pass  # a view of the frame's constants, kept for later frames: flush() places it
        elif buf is not None:
            if self._outgrown is None:
                buf.release()
            else:
                self._outgrown.append(buf)
        try:
            buf = cl.Buffer(self.gpu.ctx, cl.mem_flags.READ_WRITE, nbytes)
        except cl.Error as exc:
            raise DeviceError(f"cannot allocate {nbytes / 2**20:.0f} MiB for '{name}': "
                              f"{exc}") from None
        self._buffers[name], self._sizes[name] = buf, buf.size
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

    def flush(self, staged: list[tuple[str, np.ndarray]], views: bool = True,
              base: int = 0) -> int:
        """One host-to-device copy of every staged array (a GPU driver spends 50-100 us on
        each copy from host memory, and a frame has a dozen small ones), into one buffer
        whose sub-buffers are the staged names' buffers: made again only where the names or
        sizes differ from the frame before, so a frame's constants cost one copy.  Without
        ``views`` (Oclgrind, whose uninitialised-value check does not follow a write into a
        buffer to its sub-buffers), device-side copies from the one buffer instead.  ``base``:
        where in the one buffer these arrays start (a second flush of the frame, past the
        first's); returns where they end."""
        align = max(256, self.gpu.mem_base_addr_align // 8)
        layout, total = [], base
        for name, a in staged:  # (sizes rounded up to powers of two: fewer distinct views)
            nbytes = 1 << (max(a.nbytes, 16) - 1).bit_length()
            layout.append((name, total, nbytes))
            total += -(-nbytes // align) * align
        if total == base:
            return total
        host = np.zeros(total - base, np.uint8)
        for (_, a), (_, off, _) in zip(staged, layout, strict=True):
            host[off - base:off - base + a.nbytes] = a.reshape(-1).view(np.uint8)
        if not views:
            cl, q = self.gpu.cl, self.gpu.queue
            src = self.get(f"frame_constants_copied{base}", total - base)
            cl.enqueue_copy(q, src, host, is_blocking=False)
            for (name, a), (_, off, _) in zip(staged, layout, strict=True):
                if a.nbytes:
                    cl.enqueue_copy(q, self._buffers[name], src, byte_count=a.nbytes,
                                    src_offset=off - base)
            return total
        key = tuple(layout)
        parent = self._constants_parent
        if parent is None or parent.size < total:
            if parent is not None:  # (never released: a view of it may be held somewhere)
                self._retired.append((parent, self._constants_views))
            cl = self.gpu.cl
            size = 1 << max(16, (total - 1).bit_length())
            try:
                parent = cl.Buffer(self.gpu.ctx, cl.mem_flags.READ_WRITE, size)
            except cl.Error as exc:
                raise DeviceError(f"cannot allocate {size / 2**20:.0f} MiB for the frame's "
                                  f"constants: {exc}") from None
            self._constants_parent, self._constants_views, self._constants_key = parent, {}, ()
            self._owned.append(parent)
        if key != self._constants_key:
            # the staged names' buffers become views of the one buffer (the plain ones
            # stage() made go when nothing holds them); views are made once per place and
            # size and never released (NVIDIA's driver crashed releasing sub-buffers)
            for name, off, nbytes in layout:
                view = self._constants_views.get((off, nbytes))
                if view is None:
                    view = self._constants_views[off, nbytes] = parent.get_sub_region(
                        off, nbytes)
                    self._view_ids.add(id(view))  # (alive for good: the id stays its own)
                    self._owned.insert(0, view)
                self._buffers[name], self._sizes[name] = view, nbytes
            self._constants_key = key
        self.gpu.cl.enqueue_copy(self.gpu.queue, parent, host, dst_offset=base,
                                 is_blocking=False)
        return total


def _release_all(buffers: list) -> None:
    """Release ``buffers`` in their order (views, then the buffers they view)."""
    for b in buffers:
        try:
            b.release()
        except Exception:  # noqa: BLE001  (released already, or the platform is gone)
            pass
