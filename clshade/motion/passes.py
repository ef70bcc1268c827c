"""The motion-blur passes: per-sample velocities (velocity.cl), tile-max and neighbour-max
of them, and the reconstruction gather (motion.cl, McGuire et al. 2012); or the thesis's
depth reprojection with the camera's matrices alone (motion.cl's camera_blur)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..frame.context import stack_models
from ..frame.graph import Pass
from ..gpu import structs
from ..passes.common import float4
from .plan import blur_tile


def reprojection(frame_camera, start_camera, end_camera, aspect: float) -> np.ndarray:
    """Mat4[2] for camera_blur and build_velocity: the frame's clip space to clip space at the
    start and at the end of the exposure (the thesis's M_prev * M^-1), composed in float64."""
    vp = frame_camera.projection(aspect) @ frame_camera.view()
    inv = np.linalg.inv(vp)
    return structs.mat4(start_camera.projection(aspect) @ start_camera.view() @ inv,
                        end_camera.projection(aspect) @ end_camera.view() @ inv)


def _ends(fc):
    mp = fc.motion
    return (mp.start_scene or fc.source.at(mp.exposure.start),
            mp.end_scene or fc.source.at(mp.exposure.end))


def _stage_reprojection(fc) -> None:
    def make():
        a, e = _ends(fc)
        st = fc.settings
        fc.stage("reproject", reprojection(fc.scene.camera, a.camera, e.camera,
                                           st.width / st.height))
        return True
    fc.once("reproject", make)


@dataclass(eq=False)
class VelocityPass(Pass):
    def prepare(self, fc) -> None:
        _stage_reprojection(fc)
        a, e = _ends(fc)
        vp_a, vp_e = fc.proj @ a.camera.view(), fc.proj @ e.camera.view()
        n = len(fc.scene.objects)
        motions = np.zeros(max(1, n), structs.OBJECT_MOTION)
        if n:
            motions["clip_start"][:n] = (vp_a @ stack_models(a.objects)).reshape(n, 16)
            motions["clip_end"][:n] = (vp_e @ stack_models(e.objects)).reshape(n, 16)
        fc.stage("motions", motions)

    def encode(self, fc) -> None:
        nv, n = fc.nv, fc.n
        cs, ce = fc.pool.get("clip_start", 16 * nv), fc.pool.get("clip_end", 16 * nv)
        if nv:
            fc.launch_items("velocity.cl", "motion_vertices", nv, fc.buf("positions"),
                            fc.buf("vertex_obj"), fc.buf("motions"), cs, ce, np.uint32(nv))
        fc.launch("velocity.cl", "build_velocity", (n,), fc.local(n), fc.buf("vis_id"),
                  fc.buf("setup"), fc.buf("tris"), cs, ce, fc.buf("reproject"),
                  np.int32(fc.w), np.int32(fc.h), np.float32(2 * max(fc.w, fc.h)),
                  fc.buf("gb_vel", 8 * n))


@dataclass(eq=False)
class TilesPass(Pass):
    def encode(self, fc) -> None:
        w, h, pool = fc.w, fc.h, fc.pool
        tile = blur_tile(w, h)
        tx, ty = -(-w // tile), -(-h // tile)
        tmax, rows = pool.get("tile_max", 8 * tx * ty), pool.get("tile_rows", 8 * tx * h)
        nmax = fc.buf("neighbor_max", 8 * tx * ty)
        fc.launch("motion.cl", "tile_max_rows", (tx * h,), None, fc.buf("gb_vel"),
                  np.int32(w), np.int32(h), np.int32(tile), np.int32(tx), rows)
        fc.launch("motion.cl", "tile_max", (tx * ty,), None, rows, np.int32(h),
                  np.int32(tile), np.int32(tx), tmax)
        fc.launch("motion.cl", "neighbor_max", (tx * ty,), None, tmax, np.int32(tx),
                  np.int32(ty), nmax)


def _blur_outputs(p, fc):
    """(out, events to wait for) of a blur's kernel: the blurred image; or, with the resolve
    fused in (fuse_resolve: the pass writes 'out_u8'), the 8-bit image and what its writing
    waits for."""
    if "out_u8" not in p.writes:
        return fc.buf("blurred", 16 * fc.n), None
    fc.check("out_u8")  # the image (image_target picks its buffer)
    return fc.image_target(3 * fc.n)


@dataclass(eq=False)
class ReconstructPass(Pass):
    banded = True  # (the packing, which every band reads around its rows, with the first)

    def encode(self, fc) -> None:
        st, w, h, n, pool = fc.settings, fc.w, fc.h, fc.n, fc.pool
        tile = blur_tile(w, h)
        tx = -(-w // tile)
        out, after = _blur_outputs(self, fc)
        packed, speed = pool.get("packed", 16 * n), pool.get("speed", 4 * n)
        if fc.band is None or fc.band[0] == 0:
            fc.launch("motion.cl", "pack_samples", (n,), fc.local(n), fc.buf("color"),
                      fc.buf("gb_obj"), fc.buf("gb_pos"), fc.buf("gb_vel"),
                      float4(st.background), np.float32(2.0 * fc.scene.camera.far),
                      np.int32(tile), packed, speed, defines=self.defines or None)
        offset, size = fc.rows(w, fc.ss)
        ev = fc.launch("motion.cl", "reconstruct", size, fc.local(size[0]), packed, speed,
                       fc.buf("neighbor_max"), np.int32(w), np.int32(h), np.int32(tile),
                       np.int32(tx), np.int32(st.motion_blur), out,
                       defines=self.defines or None, wait_for=after,
                       offset=offset if fc.band else None)
        if "out_u8" in self.writes:
            fc.set_image(out, ev)


@dataclass(eq=False)
class CameraBlurPass(Pass):
    banded = True

    def prepare(self, fc) -> None:
        _stage_reprojection(fc)

    def encode(self, fc) -> None:
        st, w, h = fc.settings, fc.w, fc.h
        offset, size = fc.rows(w, fc.ss)
        out, after = _blur_outputs(self, fc)
        ev = fc.launch("motion.cl", "camera_blur", size, fc.local(size[0]), fc.buf("color"),
                       fc.buf("gb_obj"), fc.buf("gb_depth"), float4(st.background),
                       fc.buf("reproject"), np.int32(w), np.int32(h), np.int32(st.motion_blur),
                       np.float32(2 * blur_tile(w, h)), out, defines=self.defines or None,
                       wait_for=after, offset=offset if fc.band else None)
        if "out_u8" in self.writes:
            fc.set_image(out, ev)


def _span(mp) -> str:
    return f"exposure [{mp.exposure.start:.4g}, {mp.exposure.end:.4g}] s"


def velocity_pass(mp) -> VelocityPass:
    what = [f"{len(mp.moving)} moving object(s)"] + (["camera"] if mp.camera_moves else [])
    return VelocityPass("velocity", "velocity.cl", ("motion_vertices", "build_velocity"),
                        f"{', '.join(what)}; {_span(mp)}",
                        reads=("positions", "vertex_obj", "vis_id", "setup", "tris"),
                        writes=("gb_vel",), uploads=("motions", "reproject"))


def blur_passes(mp, settings) -> list[Pass]:
    """The blur of ``mp.method`` ('velocity' or 'camera'), writing 'blurred'."""
    ss = settings.supersample
    w, h = settings.width * ss, settings.height * ss
    taps = settings.motion_blur
    if mp.method == "velocity":
        k = blur_tile(w, h)
        return [
            TilesPass("tiles", "motion.cl", ("tile_max_rows", "tile_max", "neighbor_max"),
                      f"{-(-w // k)}x{-(-h // k)} tiles of {k}x{k}", reads=("gb_vel",),
                      writes=("neighbor_max",)),
            ReconstructPass("blur", "motion.cl", ("pack_samples", "reconstruct"),
                            f"tile-max reconstruction (McGuire 2012), coverage-weighted, "
                            f"{taps} taps, rendered at t = {mp.render_time:.4g} s",
                            reads=("color", "gb_obj", "gb_pos", "gb_vel", "neighbor_max"),
                            writes=("blurred",))]
    return [CameraBlurPass("blur", "motion.cl", ("camera_blur",),
                           f"the thesis: depth reprojected with the camera's matrices, "
                           f"{taps} taps, rendered at t = {mp.render_time:.4g} s",
                           reads=("color", "gb_obj", "gb_depth"), writes=("blurred",),
                           uploads=("reproject",))]


def fuse_resolve(plan: list[Pass], settings) -> list[Pass]:
    """The blur (reconstruct or camera_blur) and the resolve as one kernel where the frame
    has one sample a pixel and reads its 8-bit image alone (motion.cl's RESOLVE_U8): the
    same bytes, without the blurred and float images between them, and a launch fewer a
    band."""
    blur = next((p for p in plan if isinstance(p, (ReconstructPass, CameraBlurPass))), None)
    resolve = next((p for p in plan if p.name == "resolve"), None)
    if blur is None or resolve is None or settings.supersample != 1:
        return plan
    enc = "sRGB" if settings.srgb else "linear"
    fused = type(blur)(
        "blur", "motion.cl", blur.entry,
        f"{blur.detail}; resolved into the 8-bit image ({enc}), no float image",
        {**blur.defines, "RESOLVE_U8": 1, **({"RESOLVE_SRGB": 1} if settings.srgb else {})},
        reads=blur.reads, writes=("out_u8",),
        uploads=blur.uploads, variants=blur.variants)
    return [fused if p is blur else p for p in plan if p is not resolve]
