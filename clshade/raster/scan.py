"""Exclusive prefix sums of the rasteriser's counts: on the host (numpy) or on the device
(kernels/scan.cl, three levels of blocks at most for 2^32 items)."""

from __future__ import annotations

import numpy as np

#: kernels/scan.cl's entry points (what a pass that scans may launch)
SCAN_ENTRIES = ("scan_counts", "scan_sums", "add_offsets", "add_sum_offsets")


def exclusive_scan(enc, counts, n: int, name: str):
    """Exclusive prefix sums of the uint ``counts[0..n)`` into the buffer ``name``; returns
    it and the total (an int, read back: the host sizes the next buffer by it)."""
    gpu, pool = enc.gpu, enc.pool
    if not enc.profile.device_scan:
        out = pool.get(name, 4 * n)
        # one wait for the device (the read; the queue is in order), none for the upload:
        # on PoCL each wait costs a wake-up of its threads
        c = pool.read(counts, np.uint32, n)
        with enc.host():
            offsets = np.zeros(n, np.uint32)
            np.cumsum(c[:-1], out=offsets[1:])
            gpu.cl.enqueue_copy(gpu.queue, out, offsets, is_blocking=False)
        return out, int(c.sum(dtype=np.uint64))
    out, total_buf = device_scan(enc, counts, n, name)
    total = np.zeros(1, np.uint64)
    gpu.cl.enqueue_copy(gpu.queue, total, total_buf)
    return out, int(total[0])


def device_scan(enc, counts, n: int, name: str):
    """Exclusive prefix sums of ``counts[0..n)`` into the buffer ``name`` on the device;
    returns it and the buffer whose first ulong is the total (64 bits: exact past 2^32)."""
    pool = enc.pool
    out = pool.get(name, 4 * n)
    g = enc.profile.scan_group
    defines = {"SCAN_GROUP": g}

    def scan(src, m, dst, entry, add_entry, level):
        blocks = -(-m // (4 * g))
        sums = pool.get(f"scan_sums{level}", 8 * blocks)
        enc.launch("scan.cl", entry, (g * blocks,), (g,), src, np.uint32(m), dst, sums,
                   defines=defines)
        if blocks == 1:
            return sums
        offsets = pool.get(f"scan_offsets{level}", 8 * blocks)
        total = scan(sums, blocks, offsets, "scan_sums", "add_sum_offsets", level + 1)
        # rounded up to the group: a driver left to choose takes a divisor of m (one
        # work-item a group for a prime)
        enc.launch("scan.cl", add_entry, (g * -(-m // g),), (g,), dst, np.uint32(m), offsets,
                   defines=defines)
        return total

    return out, scan(counts, n, out, "scan_counts", "add_offsets", 0)
