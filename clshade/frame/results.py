"""What a frame gives back: the image, its float values, the passes that ran, and the
buffers asked for (G-buffer, shadow maps)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class GBuffer:
    """Per-sample surface data (supersampled size), float32 unless said otherwise.

    depth     (H, W)     z_ndc, reversed (1 on the near plane, 0 on the far plane); 0 if empty
    normal    (H, W, 3)  unit eye-space normal, facing the viewer; 0 where empty
    position  (H, W, 3)  eye-space position; 0 where empty
    object    (H, W)     int32 object index into scene.objects, -1 where empty
    triangle  (H, W)     int32 index of the visible triangle in the scene's concatenated
                         meshes (objects in order, each mesh's faces in order), -1 where empty
    velocity  (H, W, 2)  how far each sample's surface point moves on screen over the frame's
                         exposure, in samples (+x right, +y down); where no surface, the far
                         plane's motion under the camera's.  None unless velocities were
                         computed (motion blur by the velocity method, or asked for)
    color     (H, W, 3)  the lit samples before motion blur and resolve (not clamped; where
                         no surface, whatever shading left there: use ``object`` to mask)
    """

    depth: np.ndarray
    normal: np.ndarray
    position: np.ndarray
    object: np.ndarray
    triangle: np.ndarray
    velocity: np.ndarray | None = None
    color: np.ndarray | None = None


@dataclass
class Frame:
    """A rendered frame.  ``linear``: the float values ``image`` was rounded from (None
    when only the 8-bit image was asked for); ``stages``: the passes that ran, timed;
    ``shadow_maps``: clshade.shadows.maps.ShadowMap per shadow-casting light, if asked;
    ``launches``: (pass, kernel file, entry point, defines or None) of every kernel it
    launched, in order (what ran, for checking against the plan); ``readback_ms``: the
    8-bit image's copy to the host, on the device's clock."""

    image: np.ndarray          # (H, W, 3) uint8
    linear: np.ndarray | None  # (H, W, 3) float32
    stages: list
    gbuffer: GBuffer | None = None
    shadow_maps: list = field(default_factory=list)
    launches: list = field(default_factory=list)
    readback_ms: float = 0.0


class PendingFrame:
    """A frame Renderer.render_async() has queued on the device.  result() waits for it and
    returns the (H, W, 3) uint8 image; until then the host is free to queue the next frame,
    so its preparation overlaps this one's kernels."""

    def __init__(self, executor, job, image: np.ndarray, stages: list) -> None:
        self._executor, self._job = executor, job  # job None: rendered already
        self.image, self.stages = image, stages
        self.readback_ms = 0.0  # the image's copy to the host, once result() has it

    def done(self) -> bool:
        """Whether the image has arrived (result() would not wait)."""
        return self._job is None or self._job.arrived()

    def result(self) -> np.ndarray:
        """Wait for the frame; its passes' times are then set (and the renderer's .stages)."""
        if self._job is not None:
            self.readback_ms = self._executor.complete(self._job).readback_ms
            self._job = None
        self._executor.stages = self.stages
        return self.image
