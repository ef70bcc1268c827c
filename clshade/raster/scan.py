"""Exclusive prefix sums of the rasteriser's counts: on the host (numpy) or on the device
(kernels/scan.cl: in one launch with decoupled look-back, or in levels of blocks, three at
most for 2^32 items)."""

from __future__ import annotations

import numpy as np

#: kernels/scan.cl's entry points (what a pass that scans may launch)
SCAN_ENTRIES = ("scan_counts", "scan_sums", "add_offsets", "add_sum_offsets", "scan_lookback",
                "clear_lookback")

#: scan_lookback's epochs, 1 .. 2^16 - 1 (its status words keep 16 bits of one)
LOOKBACK_EPOCHS = (1 << 16) - 1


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
    if enc.profile.scan_lookback and n:
        return out, lookback_scan(enc, counts, n, out, g)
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


def lookback_scan(enc, counts, n: int, out, g: int):
    """scan.cl's scan_lookback over ``counts[0..n)`` into ``out``, in one launch; returns
    the buffer whose first ulong is the total.  Its block words and ticket are zeroed
    (clear_lookback) when first made or grown, and when the epoch wraps."""
    pool = enc.pool
    blocks = -(-n // (4 * g))
    state = pool.state.setdefault("scan_lookback", {"epoch": 0, "status": None,
                                                    "ticket": None})
    status = pool.get("scan_status", 8 * blocks)
    ticket = pool.get("scan_ticket", 4)
    defines = {"SCAN_GROUP": g}
    state["epoch"] += 1
    if (state["epoch"] > LOOKBACK_EPOCHS or status is not state["status"]
            or ticket is not state["ticket"]):
        words = status.size // 8
        enc.launch("scan.cl", "clear_lookback", (words,), None, status, np.uint32(words),
                   ticket, defines=defines)
        state.update(epoch=1, status=status, ticket=ticket)
    total = pool.get("scan_total", 8)
    enc.launch("scan.cl", "scan_lookback", (g * blocks,), (g,), counts, np.uint32(n), out,
               status, ticket, np.uint32(state["epoch"]), total, defines=defines)
    return total
