"""The device-derived knobs of a renderer: how work is split and sized on this device.

Every knob changes what a frame costs, never its bytes (tests render with each setting and
compare).  ``DeviceProfile.for_device`` picks what suits a CPU or a GPU; a renderer's
``profile`` can be replaced with ``dataclasses.replace`` to try others.
"""

from __future__ import annotations

from dataclasses import dataclass

TILE_SIDES = (4, 8, 16)
#: the largest small-triangle box side (a work-item walks up to its square)
MAX_SMALL_SIDE = 64
#: DeviceProfile.shade_lanes's choices (0: one sample a work-item, in vectors)
SHADE_LANES = (0, 1, 2, 4, 8, 16)


def _tile_side(name: str, value) -> int:
    if value not in TILE_SIDES:
        raise ValueError(f"{name} must be 4, 8 or 16, got {value!r}")
    return int(value)


def _positive(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return value


@dataclass(frozen=True)
class DeviceProfile:
    """How a renderer splits and sizes its work on one device.

    work_group          work-group size of the per-sample and per-tile kernels (None: the
                        driver's choice), used where it divides the work
    tile_size           the view rasteriser's screen tiles, pixels a side (4, 8 or 16)
    shadow_tile_size    the shadow passes' tiles (16 on a CPU, where 16-wide rows fill an
                        AVX-512 register and binning visits a quarter of the tiles; else 8)
    bin_split           binning work-items a wide triangle's tiles are spread over (1 on a
                        CPU, where one work-item walks every triangle's tiles; 256 on a GPU)
    bin_direct_tiles    with bin_split over 1: triangles whose box spans at most this many
                        tiles are binned by one work-item each, the rest (the wide list)
                        split bin_split ways (0: every triangle split)
    bin_huge_tiles      with bin_split over 1: triangles whose box spans more tiles than this
                        (and than bin_direct_tiles) have their tiles spread over all the
                        items of one launch (a few screen-filling triangles; on the H200
                        256 and 1024 were slower than 4096 on a 4K frame whose ground
                        plane has a few hundred large triangles)
    item_group          work-group size of the launches over triangles and vertices, their
                        global size rounded up to it (0: exactly n items, the driver's
                        local size: a GPU driver must then take a divisor of n)
    raster_split        fine-raster work-items per tile (1 on a CPU, one a row on a GPU)
    scan_group          work-group size of the device prefix sums (scan.cl's SCAN_GROUP)
    device_scan         prefix sums of the rasteriser's counts on the device rather than on
                        the host (numpy's cumsum after a read-back: Oclgrind, whose
                        simulation of the scan kernels costs more than they save; on the
                        2-core CPU the device's scan made frames 6-10 % faster)
    scan_lookback       with device_scan: each scan in one launch (decoupled look-back,
                        scan.cl's scan_lookback; needs 64-bit atomics) rather than two to
                        five launches of levels of blocks
    device_counts       rasteriser passes sized from the frame before (with room to spare)
                        instead of reading their counts back: the host queues a whole frame
                        without waiting; a frame that did not fit is rendered again
    async_readback      render_async() reads its image on a second queue from two output
                        buffers in turn (a GPU, whose copy engine overlaps the kernels)
    direct_shading      light pixels straight from the visibility buffer (shade_visible)
                        where nothing reads the G-buffer or the float image
    prefetch_ahead      shade_visible and build_gbuffer ask the caches for the surface this
                        many work-items ahead (surface.h's PREFETCH_AHEAD; 0: no
                        prefetches): a CPU, which runs a work-group's work-items one after
                        another and would wait on each pixel's chain of dependent loads in
                        turn (its record, its source triangle, its vertices); a GPU hides
                        them with other warps
    depth_only_shadows  shadow maps rasterised without triangle ids
    atlas_views         shadow passes write their maps in place in the atlas, from each
                        map's first texel (raster.cl's depth_base); off: each into a buffer
                        of its own, then copied into the atlas by place_map (a launch and a
                        copy a map more)
    keep_outgrown       keep buffers a frame outgrew instead of freeing them (Oclgrind, whose
                        uninitialised-value check carries a freed buffer's state into the
                        next buffer that takes its place)
    constant_views      a frame's staged constants live in sub-buffers of one buffer, reached
                        by one copy; without (Oclgrind, whose uninitialised-value check does
                        not follow a copy into a buffer to its sub-buffers), device-side
                        copies from it into their own buffers
    early_head          the plan queued in groups, each with its own upload, the device
                        starting on each while the host prepares the next: the view's
                        rasteriser; the G-buffer; the shadow maps and the shading; then the
                        velocities, their tiles and the blur (graph.head_groups)
    read_bands          where the image goes to a page-locked array (host_array()), the
                        frame's last passes (the blur and resolve, or direct shading) are
                        queued in up to this many bands of rows, each band's read of the
                        image starting as soon as it is written (1: one image, one read)
    read_band_pixels    the fewest pixels a band has (a band's launches cost the host more
                        than a small image's read saves): 3840x2160 in 8 bands, 1920x1080 in
                        2, 640x360 in one
    small_triangles     the small-triangle size class: triangles whose covered box is under
                        this many pixels a side skip binning and are drawn one work-item
                        each with 64-bit atomics (raster_small.cl); 0: every triangle binned
                        (the same bytes either way)
    small_from_source   depth-only passes with small triangles (shadow maps) draw the small
                        unclipped ones from their source triangles as they count them
                        (setup.cl's count_walk_small) and give them no record: a GPU, where
                        writing and reading 128-byte records costs more; on a 2-core CPU
                        the records' path measured faster
    setup_slots         rasteriser passes of up to this many triangles sized by counts read
                        back reserve a record slot for every unclipped triangle (setup.cl's
                        count_slots: the clip test alone, not a second setup), at
                        TriSetup's 128 bytes a triangle; larger passes count exactly
                        (0: always exact)
    clip_test_min       a slot pass in which the host proves at least this many triangles
                        need no clipping (their objects' bounds: raster/clipfree.py) counts
                        only the others; below, counting every triangle costs less than
                        the launches and the read the test takes (on a 2-core CPU: some
                        7 ms a pass saved at 1 M triangles, half a millisecond lost at 7 k;
                        within the noise from 30 k to 300 k)
    shade_lanes         the per-sample shading (shade_pixels, and shade_visible at a sample a
                        pixel) in scalar components, this many
                        samples of a row a work-item in a loop the compiler vectorises
                        (lighting_scalar.h: the same bytes): a CPU, whose driver vectorises
                        no code with vector types in it (the equation's float3s kept it one
                        sample an instruction); 0: a sample a work-item, in vectors (a GPU,
                        Oclgrind).  Frames whose shading it does not cover (shadows by the
                        bilinear, disk or PCSS filters, a user pixel shader, specular or
                        emission maps) keep that kernel
    small_min_density   a raster pass takes the small-triangle path only where it has at
                        least this many triangles a sample (its keys cost a clear and a
                        merge per sample; measured on a 2-core CPU: 0.2, under which the
                        binned path was as fast or faster); 0: wherever small_triangles is on
    """

    work_group: int | None = None
    tile_size: int = 8
    shadow_tile_size: int = 8
    bin_split: int = 1
    bin_direct_tiles: int = 16
    bin_huge_tiles: int = 4096
    item_group: int = 0
    raster_split: int = 1
    scan_group: int = 256
    device_scan: bool = False
    scan_lookback: bool = False
    device_counts: bool = False
    async_readback: bool = False
    direct_shading: bool = True
    prefetch_ahead: int = 0
    depth_only_shadows: bool = True
    atlas_views: bool = True
    keep_outgrown: bool = False
    constant_views: bool = True
    early_head: bool = False
    read_bands: int = 1
    read_band_pixels: int = 1_000_000
    small_triangles: int = 0
    small_min_density: float = 0.0
    small_from_source: bool = False
    setup_slots: int = 0
    shade_lanes: int = 0
    clip_test_min: int = 1 << 17

    def __post_init__(self) -> None:
        if not 0.0 <= float(self.small_min_density) < float("inf"):
            raise ValueError(f"small_min_density must be >= 0, got {self.small_min_density!r}")
        if (isinstance(self.small_triangles, bool) or not isinstance(self.small_triangles, int)
                or not 0 <= self.small_triangles <= MAX_SMALL_SIDE):
            raise ValueError(f"small_triangles must be 0 .. {MAX_SMALL_SIDE}, got "
                             f"{self.small_triangles!r}")
        _tile_side("tile_size", self.tile_size)
        _tile_side("shadow_tile_size", self.shadow_tile_size)
        if self.work_group is not None:
            _positive("work_group", self.work_group)
        if isinstance(self.setup_slots, bool) or not isinstance(self.setup_slots, int) \
                or self.setup_slots < 0:
            raise ValueError(f"setup_slots must be a whole number >= 0, got {self.setup_slots!r}")
        if type(self.shade_lanes) is not int or self.shade_lanes not in SHADE_LANES:
            raise ValueError(f"shade_lanes must be one of {', '.join(map(str, SHADE_LANES))}, "
                             f"got {self.shade_lanes!r}")
        _positive("read_bands", self.read_bands)
        _positive("read_band_pixels", self.read_band_pixels)
        for name in ("bin_direct_tiles", "bin_huge_tiles", "item_group", "clip_test_min",
                     "prefetch_ahead"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise ValueError(f"{name} must be a whole number >= 0, got {v!r}")
        for name in ("bin_split", "raster_split", "scan_group"):
            _positive(name, getattr(self, name))
        if self.scan_group & (self.scan_group - 1):
            raise ValueError(f"scan_group must be a power of two, got {self.scan_group}")

    @classmethod
    def for_device(cls, device) -> DeviceProfile:
        """The defaults for a pyopencl Device: a CPU's or a GPU's (and Oclgrind's)."""
        import pyopencl as cl

        cpu = bool(device.type & cl.device_type.CPU)
        oclgrind = device.platform.name == "Oclgrind"
        ext = device.extensions.split()
        atomics64 = ("cl_khr_int64_base_atomics" in ext
                     and "cl_khr_int64_extended_atomics" in ext)
        return cls(
            tile_size=8,
            # 8 under Oclgrind, whose uninitialised-value check misreads 16-lane vectors
            shadow_tile_size=16 if cpu and not oclgrind else 8,
            bin_split=1 if cpu else 256,
            item_group=0 if cpu else 256,
            raster_split=1 if cpu else 16,
            # a GPU's scans in blocks of 4096 counts (1024 work-items): a pass of up to
            # 16 M triangles scans in three launches rather than five
            scan_group=256 if cpu else 1 << (min(1024, device.max_work_group_size)
                                             .bit_length() - 1),
            device_scan=not oclgrind,
            scan_lookback=not cpu and atomics64 and not oclgrind,
            device_counts=not cpu,
            async_readback=not cpu,
            keep_outgrown=oclgrind,
            constant_views=not oclgrind,
            early_head=not cpu,
            prefetch_ahead=4 if cpu and not oclgrind else 0,
            read_bands=1 if cpu else 8,
            # bench/results/cpu-pocl-2core-sweep.json: from about 0.2 triangles a sample the
            # small path was faster on the 2-core CPU; on the H200 from about 0.02 (at
            # 0.005 the keys' clear and merge cost more than the bins they save)
            # (raster_small.cl's keys need 64-bit atomic_min: without it, everything binned)
            small_triangles=16 if atomics64 and not oclgrind else 0,
            small_min_density=0.2 if cpu else 0.02,
            small_from_source=not cpu,
            # a slot a triangle up to 2 M triangles (256 MiB of records a pass) where the
            # counts are read back (a CPU); a GPU sizes from the frame before
            setup_slots=2_000_000 if cpu else 0,
            shade_lanes=8 if cpu and not oclgrind else 0,
        )

    def local(self, n: int, max_group: int) -> tuple[int] | None:
        """The local size of a launch over ``n`` items (None: the driver's)."""
        g = self.work_group
        return (g,) if g and n % g == 0 and g <= max_group else None
