"""The view's rasteriser, as three passes over the Rasterizer component: setup (setup.cl),
bin (raster.cl: count, scan, write) and the fine raster into the visibility buffer."""

from __future__ import annotations

from dataclasses import dataclass

from ..frame.graph import Pass
from ..raster.clipfree import clip_test_off, pass_clip_runs
from ..raster.rasterizer import (
    SMALL_ENTRIES,
    Rasterizer,
    RasterJob,
    path_note,
    raster_defines,
    setup_entries,
    small_class,
    tile_grid,
)
from ..raster.scan import SCAN_ENTRIES
from .texture import MASK_READS, has_alpha_masks, mask_buffers, stage_object_maps


@dataclass(eq=False)
class SetupPass(Pass):
    def prepare(self, fc) -> None:
        fc.raster_passes += 1

    def encode(self, fc) -> None:
        st = fc.settings
        job = RasterJob(fc.buf("clip"), fc.buf("tris"), "tris", fc.nt, fc.w, fc.h, st.cull,
                        fc.profile.tile_size,
                        small=small_side(fc.scene, fc.profile, fc.nt, fc.w * fc.h))
        job.clip_runs = pass_clip_runs(fc, fc.view, fc.proj, fc.nt)
        fc.shared["view_raster"] = job
        fc.check("setup")  # the job's records
        fc.rasterizer.setup(fc, job)


@dataclass(eq=False)
class BinPass(Pass):
    def encode(self, fc) -> None:
        fc.check("setup")
        fc.rasterizer.bin(fc, fc.shared["view_raster"])


@dataclass(eq=False)
class FineRasterPass(Pass):
    def prepare(self, fc) -> None:
        if "fine_raster_masked" in self.entry:
            stage_object_maps(fc)

    def encode(self, fc) -> None:
        job = fc.shared["view_raster"]
        job.alpha = mask_buffers(fc)
        fc.rasterizer.fine(fc, job)


def slot_note(profile, ntris: int, settings) -> str:
    """What --explain says of a setup that reserves a record slot a triangle."""
    if setup_entries(profile, ntris)[0] != "count_slots":
        return ""
    reason = clip_test_off(profile, ntris, settings)
    if reason:
        return f"; a record slot a triangle, every triangle counted ({reason})"
    return "; a record slot a triangle, counting only the objects whose bounds may need clipping"


def small_side(scene, profile, ntris: int, samples: int) -> int:
    """The small-triangle size class of a raster pass of the scene (raster.small_class)."""
    return small_class(profile, ntris, samples, has_alpha_masks(scene))


def raster_passes(scene, settings, profile) -> list[Pass]:
    """setup -> bin -> raster for the camera's view."""
    ss, tile = settings.supersample, profile.tile_size
    w, h = settings.width * ss, settings.height * ss
    tris = sum(o.mesh.triangle_count for o in scene.objects)
    tx, ty, _ = tile_grid(w, h, tile)
    capped = Rasterizer.VARIANTS
    fine, masked, extra = "fine_raster", "", ()
    if has_alpha_masks(scene):
        fine, masked, extra = "fine_raster_masked", ", alpha masks", ("tris",) + MASK_READS
    small = small_side(scene, profile, tris, w * h)
    fines = (fine,) + (SMALL_ENTRIES if small else ())
    masked += "; " + path_note(profile, tris, w * h, has_alpha_masks(scene))
    rdef = raster_defines(tile, small) or {}
    return [
        SetupPass("setup", "setup.cl", setup_entries(profile, tris),
                  f"{tris} triangles, cull {settings.cull}" + slot_note(profile, tris, settings),
                  reads=("clip", "tris"),
                  writes=("setup",), variants=SCAN_ENTRIES + capped),
        BinPass("bin", "raster.cl", ("clear_counts", "bin_count", "bin_write"),
                f"{tx}x{ty} tiles of {tile}x{tile}"
                + (f", boxes {small}x{small} px and up" if small else ""), rdef,
                reads=("setup",),
                writes=("tile_lists",), variants=SCAN_ENTRIES + capped),
        FineRasterPass("raster", "raster.cl" + ("+raster_small.cl" if small else ""), fines,
                       f"{w}x{h} samples" + masked, rdef,
                       reads=("setup", "tile_lists") + extra, writes=("vis_depth", "vis_id"),
                       uploads=("object_maps",) if extra else ()),
    ]
