"""The Rasterizer: setup -> bin -> fine raster of one pass over a triangle list.

Each pass is a RasterJob (its clip-space vertices, triangles, size, culling and tile size).
``setup`` clips, snaps and culls the triangles into TriSetup records (setup.cl); ``bin``
lists each record in the screen tiles its box touches (raster.cl: count, scan, write);
``fine`` rasterises every tile's list with exact 64-bit edge functions into a depth and a
visibility buffer.  How the records and lists are sized is the pass's Sizing:

- ReadBack: the host reads the two totals back and sizes the buffers exactly (two waits);
- FromFrameBefore: the buffers get the room the same pass needed in the frame before, plus
  a quarter; capped kernels write what fits and leave the totals in 'count_stats', which the
  host reads with the image; a frame where a pass did not fit is rendered again (the
  executor's one loop), and that pass is sized by ReadBack once more.

New raster paths (by triangle size class) slot in as further stages of a job.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..codes import CULL
from ..errors import DeviceError
from ..gpu import structs
from .scan import device_scan, exclusive_scan

#: how many counted passes' sizes are remembered before they are all forgotten
MAX_REMEMBERED = 256
#: the wide kernels' rows: records of the wide list taken at once (each split bin_split ways)
WIDE_ROWS = 1024
#: raster.cl's wide_tiles for "no record is wide" (one work-item walks every record's tiles)
NONE_WIDE = 0xFFFFFFFF


def tile_grid(w: int, h: int, tile: int) -> tuple[int, int, int]:
    """(tiles across, tiles down, tiles) of a w x h sample grid in tile x tile tiles."""
    tx, ty = -(-w // tile), -(-h // tile)
    return tx, ty, tx * ty


def raster_defines(tile: int, small: int = 0) -> dict | None:
    """raster.cl's defines for a tile side (8 is the header's default) and the small-triangle
    size class (0: none, every record binned)."""
    d = {} if tile == 8 else {"TILE_SIZE": tile}
    if small:
        d["SMALL_SIDE"] = small
    return d or None


def small_class(profile, ntris: int, samples: int, masked: bool = False) -> int:
    """The small-triangle size class a raster pass of ``ntris`` triangles over ``samples``
    samples takes (0: every triangle binned): the profile's, where the pass is dense enough
    (DeviceProfile.small_min_density) and has no alpha masks (the fine raster tests them)."""
    if masked or not profile.small_triangles or not ntris:
        return 0
    return profile.small_triangles if ntris >= profile.small_min_density * samples else 0


def from_source(profile) -> bool:
    """Whether a depth-only pass's small triangles are drawn from their source triangles
    as they are counted (setup.cl's count_walk_small) rather than from records."""
    return profile.depth_only_shadows and profile.small_from_source


def path_note(profile, ntris: int, samples: int, masked: bool = False,
              depth_only: bool = False) -> str:
    """Which raster path a pass of ``ntris`` triangles over ``samples`` samples takes and
    why, for --explain (small_class decides; ``depth_only``: a shadow map's pass)."""
    small = small_class(profile, ntris, samples, masked)
    if small:
        if depth_only and from_source(profile):
            return (f"boxes under {small}x{small} px by atomics, from their source "
                    "triangles as they are counted (setup.cl's count_walk_small)")
        return f"boxes under {small}x{small} px by atomics (raster_small.cl)"
    if masked and profile.small_triangles:
        return "all binned: alpha masks are tested in the fine raster"
    if not profile.small_triangles:
        return "all binned (the profile's small_triangles is 0)"
    if not ntris:
        return "no triangles"
    return (f"all binned: {ntris / max(samples, 1):.2f} triangles a sample, under the "
            f"{profile.small_min_density:g} this device's small path needs")


def setup_entries(profile, ntris: int, walk: bool = False) -> tuple[str, str]:
    """The setup pass's two kernels for ``ntris`` triangles: a record slot a triangle
    (count_slots, setup_slots) where the counts are read back and the profile's setup_slots
    allows that many, else the exact count (count_triangles, setup_triangles); ``walk``: a
    depth-only pass whose count draws its small triangles (count_walk_small)."""
    if walk:
        return "count_walk_small", "setup_triangles"
    if not profile.device_counts and ntris <= profile.setup_slots:
        return "count_slots", "setup_slots"
    return "count_triangles", "setup_triangles"


def raster_path(text: str) -> dict | None:
    """The DeviceProfile fields a raster path names: 'auto' (None: the device's own
    choice), 'binned' (every triangle through the tiles) or 'small[:N]' (boxes under N
    pixels a side, default 16, by atomics in every pass, whatever its density).  ValueError
    for anything else."""
    from ..gpu.profile import MAX_SMALL_SIDE

    t = str(text).strip().lower()
    if t == "auto":
        return None
    if t == "binned":
        return {"small_triangles": 0}
    name, _, side = t.partition(":")
    if name == "small" and (not side or (side.isdigit() and 1 <= int(side) <= MAX_SMALL_SIDE)):
        return {"small_triangles": int(side or 16), "small_min_density": 0.0}
    raise ValueError(f"expected auto, binned or small[:N] (N = 1 .. {MAX_SMALL_SIDE}), "
                     f"got {text!r}")


#: what a pass with small triangles launches beyond the binned path's kernels
SMALL_ENTRIES = ("clear_keys", "raster_small", "merge_small")
#: what a depth-only pass (a shadow map) with small triangles launches instead
SMALL_DEPTH_ENTRIES = ("raster_small_depth", "count_walk_small", "clear_depth")


#: a slot pass counts only its possibly clipped runs where they are at most this many and
#: hold at most half its triangles (each run costs launches and a read)
MAX_CLIPPED_RUNS = 16


def few_clipped(runs: list, ntris: int, minimum: int = 0) -> bool:
    """Whether a slot pass of ``ntris`` triangles whose possibly clipped ones are ``runs``
    counts those alone (ReadBack._slots_by_runs) rather than every triangle: at least
    ``minimum`` (DeviceProfile.clip_test_min) proved unclipped."""
    clipped = sum(b - a for a, b in runs)
    return (len(runs) <= MAX_CLIPPED_RUNS and clipped <= ntris // 2
            and ntris - clipped >= max(minimum, 1))


def room(n: int, extra: int) -> int:
    """Room for ``n`` items and some to spare: the capacity a counted pass is given."""
    return n + n // 4 + extra


def check_pairs(total: int) -> int:
    """A pass's triangle-tile pairs, which index the bin lists with 32 bits."""
    if total >= 2**32:
        raise DeviceError(f"{total} triangle-tile pairs overflow the bin lists; "
                          "render smaller or with fewer triangles")
    return total


@dataclass(eq=False)
class RasterJob:
    """One pass of the rasteriser.  ``depth_only``: the depth alone (shadow maps; the pass's
    own 'sm_' buffers, so the view's records and ids outlive it); ``depth_out``: the buffer
    the depth goes to (default the pass's 'vis_depth')."""

    clip: object
    tris: object
    tris_name: str
    ntris: int
    width: int
    height: int
    cull: str
    tile: int
    depth_only: bool = False
    depth_out: object = None
    #: the index in ``depth_out`` of the pass's first sample (a shadow map's place in the
    #: atlas, which the pass writes in place)
    depth_base: int = 0
    #: alpha masks: (uvs, object_maps, tex, tex_levels, texels), the buffers the masked
    #: fine raster reads with the job's triangles; None: no object is masked
    alpha: tuple | None = None
    #: the small-triangle size class (DeviceProfile.small_triangles; 0: every record binned;
    #: masked jobs bin everything, the alpha test being the fine raster's)
    small: int = 0
    #: setup.cl's defines: SMALL_SIDE in a depth-only pass with small triangles drawn from
    #: their sources (DeviceProfile.small_from_source), whose small unclipped triangles get
    #: no record (count_walk_small draws them as it counts); else None
    setup_defines: dict | None = None
    #: the triangle ranges [a, b) that may need clipping (clipfree.py: the host proved the
    #: rest need none), for a pass with a record slot a triangle; None: any may
    clip_runs: list | None = None
    # filled in as the stages run
    sizing: object = None
    setup: object = None
    sides: object = None  # a byte a record: its box's longer side (setup.cl; 0: empty)
    lists: tuple = ()  # tile offsets, tile counts, tile triangle lists
    vis_id: object = None

    def buffer(self, name: str) -> str:
        return "sm_" + name if self.depth_only else name

    def depth(self, pool):
        """The buffer the pass's depth goes to: ``depth_out``, else its 'vis_depth'."""
        if self.depth_out is not None:
            return self.depth_out
        return pool.get(self.buffer("vis_depth"), 4 * self.width * self.height)


def count_launch(enc, job, entry: str, cull, counts) -> None:
    """The setup's count (``entry``) of the job's triangles into ``counts``; with
    count_walk_small, its depth cleared first (-1.0, empty) and the small triangles drawn
    into it."""
    args = (job.clip, job.tris, np.uint32(job.ntris), np.int32(job.width),
            np.int32(job.height), cull, counts)
    if entry == "count_walk_small":
        depth = job.depth(enc.pool)
        npix = np.uint32(job.width * job.height)
        enc.launch_items("setup.cl", "clear_depth", int(npix), depth, np.uint32(job.depth_base),
                         npix, defines=job.setup_defines)
        args += (depth, np.uint32(job.depth_base))
    enc.launch_items("setup.cl", entry, job.ntris, *args, defines=job.setup_defines)


class ReadBack:
    """Sizing by counts read back: the records and bin lists sized exactly (or, where
    DeviceProfile.setup_slots allows, a record slot for every unclipped triangle)."""

    def __init__(self, remember=None) -> None:
        self.nsetup = self.pairs = 0
        self.cleared = 0  # (the bin counts are cleared by Rasterizer.bin)
        self.remember = remember  # (rasterizer, key): the room later frames get

    def setup(self, enc, job, cull) -> None:
        pool, nt = enc.pool, job.ntris
        count, setup = setup_entries(enc.profile, nt, from_source_small(job))
        runs = job.clip_runs if count == "count_slots" else None
        offsets = "tri_offsets"
        if nt and runs is not None and few_clipped(runs, nt, enc.profile.clip_test_min):
            # (a buffer of their own: under Oclgrind, kernel writes past a shorter host
            # write's end into a buffer are not marked written)
            offsets = "tri_slots"
            self.nsetup = self._slots_by_runs(enc, job, cull, runs, offsets)
        elif nt:
            counts = pool.get("tri_counts", 4 * nt)
            count_launch(enc, job, count, cull, counts)
            _, self.nsetup = exclusive_scan(enc, counts, nt, "tri_offsets")
        job.setup = pool.get(job.buffer("setup"), structs.TRI_SETUP.itemsize * self.nsetup)
        job.sides = pool.get(job.buffer("sides"), max(self.nsetup, 4))
        if self.nsetup:
            enc.launch_items("setup.cl", setup, nt, job.clip, job.tris,
                             np.uint32(nt), np.int32(job.width), np.int32(job.height), cull,
                             pool[offsets], job.setup, job.sides,
                             defines=job.setup_defines)

    @staticmethod
    def _slots_by_runs(enc, job, cull, runs, name: str) -> int:
        """The offsets (into buffer ``name``) for setup_slots where only the triangles of
        ``runs`` (ranges [a, b)) may need clipping: those counted (count_slots from a global
        offset over each run), their counts read back and their offsets computed here,
        every other triangle one slot (slot_offsets); returns the records' total."""
        gpu, pool, nt = enc.gpu, enc.pool, job.ntris
        counts = pool.get("tri_counts", 4 * nt)
        offsets = pool.get(name, 4 * nt)
        size = (np.int32(job.width), np.int32(job.height), cull)
        for a, b in runs:
            enc.launch("setup.cl", "count_slots", (b - a,), None, job.clip, job.tris,
                       np.uint32(b), *size, counts, defines=job.setup_defines, offset=(a,))
        m = sum(b - a for a, b in runs)
        got = np.empty(m, np.uint32)
        at = 0
        for a, b in runs:  # (the queue is in order: the last read waits for every count)
            gpu.cl.enqueue_copy(gpu.queue, got[at:at + b - a], counts, src_offset=4 * a,
                                is_blocking=False)
            at += b - a
        if runs:  # (nothing counted: nothing to wait for)
            gpu.queue.finish()
        with enc.host():
            # each run's offsets, one after another: the records before each triangle
            given = np.empty(m, np.uint32)
            before, t, at = 0, 0, 0
            for a, b in runs:
                before += a - t  # the one-slot triangles before the run
                c = got[at:at + b - a]
                given[at] = before
                np.cumsum(c[:-1], out=given[at + 1:at + b - a])
                given[at + 1:at + b - a] += np.uint32(before)
                before += int(c.sum(dtype=np.uint64))
                t, at = b, at + b - a
            total = before + nt - t
        runs_buf = pool.get("slot_runs", 4 * m)
        if m:  # (a copy of no bytes is an error to OpenCL)
            gpu.cl.enqueue_copy(gpu.queue, runs_buf, given, is_blocking=False)
        first, t, at = 0, 0, 0
        for a, b in runs + [(nt, nt)]:
            if a > t:  # one slot each
                enc.launch_items("setup.cl", "slot_offsets", a - t, offsets, np.uint32(t),
                                 np.uint32(a - t), np.uint32(first), runs_buf, np.int32(0))
                first += a - t
            if b > a:  # the run's own, from the host
                enc.launch_items("setup.cl", "slot_offsets", b - a, offsets, np.uint32(a),
                                 np.uint32(b - a), np.uint32(at), runs_buf, np.int32(1))
                first = int(given[at + b - a - 1]) + int(got[at + b - a - 1])
                at += b - a
            t = b
        return total

    @property
    def records(self) -> int:
        return self.nsetup

    def lists(self, enc, job, tile_counts, ntiles):
        offsets, total = exclusive_scan(enc, tile_counts, ntiles, "tile_offsets")
        self.pairs = check_pairs(total)
        return offsets, total, "bin_write", ()

    def done(self, enc) -> None:
        if self.remember is not None:  # room for later frames
            rasterizer, key = self.remember
            rasterizer.remember(key, (room(self.nsetup, 256),
                                      room(self.pairs if self.nsetup else 0, 1024)))
            enc.checks.append(None)  # a pass the host sized itself: nothing to check


class FromFrameBefore:
    """Sizing by the room the pass needed in an earlier frame: no read-backs; the totals go
    to 'count_stats' (two uints a pass, at ``slot``) for the host to check with the image."""

    def __init__(self, key, caps: tuple[int, int], slot: int) -> None:
        self.key, self.caps, self.slot = key, caps, slot
        self.cleared = 0  # the bin counts setup zeroed (tile_counts[0..cleared))

    def setup(self, enc, job, cull) -> None:
        pool, nt = enc.pool, job.ntris
        cap_s = self.caps[0]
        counts = pool.get("tri_counts", 4 * nt)
        count_launch(enc, job, "count_walk_small" if from_source_small(job)
                     else "count_triangles", cull, counts)
        offsets, total = device_scan(enc, counts, nt, "tri_offsets")
        job.setup = pool.get(job.buffer("setup"), structs.TRI_SETUP.itemsize * cap_s)
        job.sides = pool.get(job.buffer("sides"), max(cap_s, 4))
        # over the room too: the records past the triangles' get empty boxes; and the bin
        # counts zeroed for the binning (a launch fewer: Rasterizer.bin's clear_counts)
        counted, tile_counts = bin_counts(enc, job)
        enc.launch_items("setup.cl", "setup_triangles_capped", max(nt, cap_s), job.clip,
                         job.tris, np.uint32(nt), np.int32(job.width), np.int32(job.height), cull,
                         offsets, job.setup, job.sides, np.uint32(cap_s), total,
                         pool["count_stats"], np.uint32(self.slot), tile_counts,
                         np.uint32(counted), defines=job.setup_defines)
        self.cleared = counted

    @property
    def records(self) -> int:
        return self.caps[0]

    def lists(self, enc, job, tile_counts, ntiles):
        cap_p = self.caps[1]
        offsets, total = device_scan(enc, tile_counts, ntiles, "tile_offsets")
        # (bin_write_capped checks the total: stats, and the counts cleared if over the room)
        return offsets, cap_p, "bin_write_capped", (
            np.uint32(cap_p), tile_counts, np.uint32(ntiles), total, enc.pool["count_stats"],
            np.uint32(self.slot + 1))

    def done(self, enc) -> None:
        pass


def bin_counts(enc, job):
    """(how many bin counts a pass clears, their buffer 'tile_counts'): its tiles', and
    after them the wide lists' two lengths (a GPU, bin_split over 1); the buffer holds
    ntiles + 2."""
    ntiles = tile_grid(job.width, job.height, job.tile)[2]
    return (ntiles + (2 if enc.profile.bin_split > 1 else 0),
            enc.pool.get("tile_counts", 4 * (ntiles + 2)))


def from_source_small(job) -> bool:
    """Whether the job's count draws its small triangles (count_walk_small), which then
    get no record, into a depth the fine raster merges into (raster.cl's DEPTH_MERGE)."""
    return bool(job.setup_defines and job.setup_defines.get("SMALL_SIDE"))


class Rasterizer:
    """The rasteriser of one renderer: the room its counted passes need (remembered across
    frames) and the page-locked arrays their totals are read into."""

    #: the entry points a pass of the rasteriser may launch beyond its stages' own
    VARIANTS = ("setup_triangles_capped", "bin_write_capped", "count_slots",
                "setup_slots", "slot_offsets", "bin_count_wide", "bin_write_wide")

    def __init__(self) -> None:
        self._capacity: dict = {}
        self._stats_pool: list = []

    # ------------------------------------------------------------------ the stages

    def setup(self, enc, job: RasterJob) -> None:
        """Clip, snap and cull the job's triangles into TriSetup records, sized by the
        frame before where ``enc.checks`` is a list and this pass has been seen."""
        cull = np.int32(CULL[job.cull])
        if job.small and job.depth_only and from_source(enc.profile):
            job.setup_defines = {"SMALL_SIDE": job.small}
        if job.depth_only and enc.profile.depth_only_shadows and job.alpha is None:
            # the depth's half of each record alone (the fine raster's DEPTH_ONLY build and
            # raster_small_depth read no more)
            job.setup_defines = {**(job.setup_defines or {}), "DEPTH_RECORDS": 1}
        counted = bool(job.ntris and enc.profile.device_counts and enc.checks is not None)
        key = caps = None
        if counted:
            key = (len(enc.checks), job.width, job.height, job.ntris, job.tris_name, job.cull,
                   job.tile, job.depth_only)
            caps = self._capacity.get(key)
        if caps is not None:
            job.sizing = FromFrameBefore(key, caps, 2 * len(enc.checks))
            enc.checks.append((key, job.sizing.slot, caps))
        else:
            job.sizing = ReadBack((self, key) if counted else None)
        job.sizing.setup(enc, job, cull)

    def bin(self, enc, job: RasterJob) -> None:
        """List each record in the tiles its box touches: count, scan, write.  With a
        bin_split over 1 (a GPU), records spanning more than DeviceProfile.bin_direct_tiles
        tiles go to a device-side wide list, whose tiles the wide kernels spread over
        bin_split work-items a record, and those over bin_huge_tiles to a huge list, whose
        tiles the same kernels spread over all their items; the rest are binned one
        work-item a record."""
        pool, sizing, profile = enc.pool, job.sizing, enc.profile
        rdef = raster_defines(job.tile, job.small)
        tiles_x, _, ntiles = tile_grid(job.width, job.height, job.tile)
        n, split = sizing.records, profile.bin_split
        # the tile counts, and after them the wide lists' two lengths (GPUs)
        counted, tile_counts = bin_counts(enc, job)
        if sizing.cleared < counted:  # (else the setup zeroed them)
            enc.launch("raster.cl", "clear_counts", (counted,), None, tile_counts,
                       np.uint32(counted), defines=rdef)
        if n:
            wide_tiles = np.uint32(NONE_WIDE if split == 1 else profile.bin_direct_tiles)
            huge_tiles = np.uint32(NONE_WIDE if split == 1 else
                                   max(profile.bin_huge_tiles, profile.bin_direct_tiles))
            wide = pool.get(job.buffer("bin_wide"), 4 * 2 * n if split > 1 else 4)
            wide_grid = (min(n, WIDE_ROWS), split)
            nt = np.uint32(ntiles)
            enc.launch_items("raster.cl", "bin_count", n, job.setup, job.sides, np.uint32(n),
                             np.int32(tiles_x), tile_counts, nt, wide_tiles, huge_tiles, wide,
                             defines=rdef)
            if split > 1:
                enc.launch("raster.cl", "bin_count_wide", wide_grid, None, job.setup,
                           np.uint32(n), np.int32(tiles_x), tile_counts, nt, wide,
                           defines=rdef)
            offsets, entries, write, extra = sizing.lists(enc, job, tile_counts, ntiles)
            cursor = pool.get("tile_cursor", 4 * ntiles)
            enc.copy(cursor, offsets, 4 * ntiles)
            tile_tris = pool.get("tile_tris", 4 * entries)
            enc.launch_items("raster.cl", write, n, job.setup, job.sides, np.uint32(n),
                             np.int32(tiles_x), cursor, tile_tris, wide_tiles, *extra,
                             defines=rdef)
            if split > 1:
                enc.launch("raster.cl", "bin_write_wide", wide_grid, None, job.setup,
                           np.uint32(n), np.int32(tiles_x), tile_counts, nt, wide, cursor,
                           tile_tris, np.uint32(entries), defines=rdef)
        else:  # empty lists: every tile's offset 0 (read, though no entry is)
            offsets, tile_tris = pool.get("tile_offsets", 4 * ntiles), pool.get("tile_tris", 4)
            enc.launch("raster.cl", "clear_counts", (ntiles,), None, offsets,
                       np.uint32(ntiles), defines=rdef)
        job.lists = (offsets, tile_counts, tile_tris)
        sizing.done(enc)

    def fine(self, enc, job: RasterJob):
        """Rasterise every tile's list: depth into ``job.depth_out`` (else the pass's
        'vis_depth'), ids into its 'vis_id' (returned)."""
        pool, w, h, ts = enc.pool, job.width, job.height, job.tile
        tiles_x, _, ntiles = tile_grid(w, h, ts)
        depth = job.depth(pool)
        job.vis_id = pool.get(job.buffer("vis_id"), 4 * w * h)
        rdef = raster_defines(ts, job.small)  # (the bins' program: SMALL_SIDE is theirs)
        if job.depth_only and enc.profile.depth_only_shadows:
            rdef = dict(rdef or {}, DEPTH_ONLY=1)
            if from_source_small(job):  # (the count drew the small triangles)
                rdef["DEPTH_MERGE"] = 1
        split = min(enc.profile.raster_split, ts)
        lsize = enc.local(ntiles)
        masks = () if job.alpha is None else (job.tris, *job.alpha)
        enc.launch("raster.cl", "fine_raster_masked" if masks else "fine_raster",
                   (ntiles, split), (lsize[0], 1) if lsize else None, job.setup, *job.lists,
                   np.int32(tiles_x), np.int32(w), np.int32(h), *masks, depth,
                   np.uint32(job.depth_base), job.vis_id, defines=rdef)
        if job.small and job.sizing.records:
            self._small(enc, job, depth, bool(rdef and rdef.get("DEPTH_ONLY")))
        return job.vis_id

    def _small(self, enc, job: RasterJob, depth, depth_only: bool) -> None:
        """The records the bins left out (raster_small.cl): their keys, then the nearer of
        each sample's key and the fine raster's; in a depth-only pass, their depths straight
        into the fine raster's (with the small triangles setup made no record for drawn
        already: setup.cl's count_walk_small)."""
        n, records = job.width * job.height, job.sizing.records
        sdef = {"SMALL_SIDE": job.small}
        if depth_only:  # the small records (clipped triangles)
            if records:
                enc.launch_items("raster_small.cl", "raster_small_depth", records, job.setup,
                                 job.sides, np.uint32(records), np.int32(job.width), depth,
                                 np.uint32(job.depth_base), defines=sdef)
            return
        # the keys buffer and how many of its first keys are clear: merge_small clears what
        # it reads, so a pass after the first clears only where its samples reach further
        name = job.buffer("small_keys")
        keys = enc.pool.get(name, 8 * n)
        state = enc.pool.state
        held, clear = state.get(name, (None, 0))
        if held is not keys or clear < n:
            enc.launch("raster_small.cl", "clear_keys", (n,), None, keys, np.uint32(n),
                       defines=sdef)
            clear = n
        state[name] = (None, 0)  # (dirty from here until the merge is queued)
        enc.launch_items("raster_small.cl", "raster_small", records, job.setup, job.sides,
                         np.uint32(records), np.int32(job.width), keys, defines=sdef)
        enc.launch("raster_small.cl", "merge_small", (n,), None, keys, np.uint32(n), depth,
                   np.uint32(job.depth_base), job.vis_id, defines=sdef)
        state[name] = (keys, clear)

    def draw(self, enc, job: RasterJob):
        """All three stages, charged to the encoder's current pass."""
        self.setup(enc, job)
        self.bin(enc, job)
        return self.fine(enc, job)

    # ------------------------------------------------------------------ sizing

    def remember(self, key, caps: tuple[int, int]) -> None:
        if len(self._capacity) >= MAX_REMEMBERED:  # forgotten wholesale, so it cannot grow
            self._capacity.clear()
        self._capacity[key] = caps

    @property
    def capacity(self) -> dict:
        """The room each counted pass gets: (TriSetup records, bin-list entries) by pass."""
        return self._capacity

    def read_totals(self, gpu, pool, checks):
        """Queue the read of a frame's counted totals: (host array, event), or None where no
        pass was counted."""
        if not checks or not any(checks):
            return None
        need = 2 * len(checks)
        counts = next((a for a in self._stats_pool if len(a) >= need), None)
        if counts is None:
            counts = gpu.host_array((max(need, 64),), np.uint64)
        else:
            self._stats_pool.remove(counts)
        ev = gpu.cl.enqueue_copy(gpu.queue, counts[:need], pool["count_stats"],
                                 is_blocking=False)
        return counts, ev

    def overflowed(self, checks, totals) -> bool:
        """Wait for a frame's totals; whether a counted pass's records or lists did not fit.
        Such a pass forgets its room, so the frame rendered again sizes it by ReadBack (and
        learns new room).  The host array goes back to the pool."""
        counts, event = totals
        event.wait()
        try:
            overflow = False
            for check in checks:
                if check is None:
                    continue
                key, slot, (cap_s, cap_p) = check
                need_s, need_p = int(counts[slot]), check_pairs(int(counts[slot + 1]))
                if need_s > cap_s or need_p > cap_p:
                    if self._capacity.get(key) == (cap_s, cap_p):
                        del self._capacity[key]
                    overflow = True
            return overflow
        finally:
            self._stats_pool.append(counts)
