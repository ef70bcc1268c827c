"""A sequence of frames rendered and written, the device and the host kept busy together.

Each frame is queued on the device before the one before it is taken (Renderer.
render_async), and each image taken is handed to a pool of threads that encode and write it
(EncodePool), so rendering, encoding and writing overlap.  Every frame's time is kept,
split the way a sequence spends it: ``render_ms`` (the device's passes), ``readback_ms``
(the image's copy to the host), ``encode_ms`` and ``write_ms``.  ``clshade render
--frames`` and each Ray worker (clshade.apps.batch) render through ``render_sequence``.
"""

from __future__ import annotations

import contextlib
import os
import platform
import threading
from pathlib import Path

from .output import EncodePool, save_atomic


class HostArrays:
    """Arrays to read frames into, made by ``make(shape)`` (Renderer.host_array: page-locked,
    which a GPU copies into about four times as fast, and slow to allocate) and kept for
    the next sequence: ``take`` one, ``give`` them back once their frames are written."""

    def __init__(self, make) -> None:
        self.make, self.free, self.lock = make, {}, threading.Lock()

    def take(self, shape) -> object:
        with self.lock:
            spare = self.free.get(tuple(shape))
            if spare:
                return spare.pop()
        return self.make(tuple(shape))

    def give(self, arrays) -> None:
        with self.lock:
            for a in arrays:
                self.free.setdefault(a.shape, []).append(a)


def frame_timing(frame: int, pending, device: str) -> dict:
    """A finished frame's times (PendingFrame ``pending``, its result taken)."""
    device_ms = sum(s.ms for s in pending.stages)
    return {"frame": frame, "render_ms": round(device_ms, 3),
            "readback_ms": round(pending.readback_ms, 3),
            "ms": round(device_ms + pending.readback_ms, 3),
            "worker": f"{platform.node()}:{os.getpid()}", "device": device,
            "stages_ms": {s.name: round(s.ms, 3) for s in pending.stages}}


def render_sequence(render, device: str, jobs, srgb: bool | None = None,
                    compression: int | None = None, threads: int = 1, sink=None,
                    on_frame=None, skip_existing: bool = False, before=None,
                    lock=None, arrays: HostArrays | None = None,
                    shape=None) -> dict[int, dict]:
    """Render ``jobs`` ((frame, scene time, output path) each), ``render(t, out)``
    queuing the frame at time t (a PendingFrame: Renderer.render_async; ``device`` names
    its device; ``out``: the array to read it into, or None), and write each image to its
    path (save_atomic: ``srgb``, PNG ``compression``) from ``threads`` threads; or, with
    ``sink(frame, image)``, give each image to ``sink`` on this thread instead (a video's
    encoder).

    on_frame(k, frame, pending)  called after the k-th frame (from 1) is taken
    before(frame)                called before each frame is queued
    skip_existing                frames whose file exists are left alone
    lock                         held while frames render, not while the last are written
    arrays, shape                where to read the frames into: one array of ``shape``
                                 for each frame that can be in flight, taken from
                                 ``arrays`` and given back at the end (None: a new array
                                 each frame)

    Returns each frame's times (frame_timing, with encode_ms and write_ms once written).
    A failed write stops the sequence (the frames handed over before it are finished) and
    is raised; so is an interruption, after the frame already queued is taken."""
    timings: dict[int, dict] = {}

    def write(image, path, frame):
        enc, wr = save_atomic(image, Path(path), srgb, compression)
        timings[frame].update(encode_ms=round(enc, 3), write_ms=round(wr, 3))

    pool = None if sink is not None else EncodePool(threads, write)
    # a frame's array is reused once the frame written from it is done: at most
    # pool.limit frames are being written, one is being taken and one is queued
    ring = [] if arrays is None else [None] * ((pool.limit if pool else 0) + 2)
    taken = 0
    queued_count = 0

    def array():
        nonlocal queued_count
        if not ring:
            return None
        k = queued_count % len(ring)
        queued_count += 1
        if ring[k] is None:
            ring[k] = arrays.take(shape)
        return ring[k]

    def finish(frame, path, pending):
        nonlocal taken
        image = pending.result()
        timings[frame] = frame_timing(frame, pending, device)
        if sink is not None:
            sink(frame, image)
        else:
            pool.submit(image, path, frame)
        taken += 1
        if on_frame is not None:
            on_frame(taken, frame, pending)

    queued = None
    try:
        with lock if lock is not None else contextlib.nullcontext():
            for frame, t, path in jobs:
                if skip_existing and Path(path).exists():
                    continue
                if before is not None:
                    before(frame)
                try:
                    nxt = (frame, path, render(t, array()))
                except BaseException:  # interrupted (or failed): the queued frame is kept
                    if queued is not None:
                        finish(*queued)
                    raise
                if queued is not None:
                    finish(*queued)
                queued = nxt
            if queued is not None:
                finish(*queued)
        if pool is not None:
            pool.close()
            pool = None
    finally:
        if pool is not None:  # (an interruption: the frames handed over are finished)
            try:
                pool.close()
            except Exception:  # noqa: BLE001  (the first error is the one already raised)
                pass
        if arrays is not None:  # every write from them is done
            arrays.give([a for a in ring if a is not None])
    return timings
