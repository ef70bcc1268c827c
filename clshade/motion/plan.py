"""What a frame does about motion: which blur method, and the time it renders at."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..scene.animation import Exposure


@dataclass(frozen=True)
class MotionPlan:
    """What a frame does about motion: which blur method (None: none), the time the frame's
    geometry is rendered at, and what moves over the exposure."""

    method: str | None
    render_time: float
    exposure: Exposure
    camera_moves: bool = False
    moving: tuple[int, ...] = ()
    #: the scene at the exposure's start and end (None when nothing is animated)
    start_scene: object = field(default=None, repr=False, compare=False)
    end_scene: object = field(default=None, repr=False, compare=False)

    @property
    def anything_moves(self) -> bool:
        return self.camera_moves or bool(self.moving)


def _differs(a: tuple, b: tuple) -> bool:
    """Whether two poses (tuples of float 3-vectors) differ by more than 1e-12 anywhere."""
    return any(abs(x - y) > 1e-12 for va, vb in zip(a, b, strict=True)
               for x, y in zip(va, vb, strict=True))


def motion_plan(scene, settings) -> MotionPlan:
    """Blur only where something moves while the shutter is open and samples were asked for;
    the image-space methods render the middle of the exposure and blur both ways from it."""
    ex = settings.exposure
    camera_moves, moving = False, ()
    a = b = None
    if scene.animated and ex.length > 0.0:
        a, b = scene.at(ex.start), scene.at(ex.end)
        # (a pose is all that at() changes: the camera's position and target, an object's
        # translate and rotate; compared as numbers, not as matrices, and only where moved)
        ca, cb = a.camera, b.camera
        camera_moves = ca is not cb and _differs((ca.position, ca.target),
                                                 (cb.position, cb.target))
        moving = tuple(i for i, (oa, ob) in enumerate(zip(a.objects, b.objects, strict=True))
                       if oa is not ob and _differs((oa.translate, oa.rotate),
                                                    (ob.translate, ob.rotate)))
    method = None
    if settings.motion_blur > 0 and (camera_moves or moving):
        method = settings.motion_blur_method
        if method == "auto":
            method = "velocity" if moving else "camera"
    render_time = ex.mid if method in ("velocity", "camera") else settings.time
    if method == "camera" and not camera_moves:
        method = None  # the thesis's method sees only the camera: nothing to blur
    return MotionPlan(method, render_time, ex, camera_moves, moving, a, b)


def blur_tile(w: int, h: int) -> int:
    """The reconstruction filter's tile size K in samples: the longest blur radius, so a
    blur is at most 2K long (1/16 of the larger side of the sample grid, 8 .. 64)."""
    return int(min(64, max(8, -(-max(w, h) // 32))))
