"""Time and motion: how objects and the camera move, and the exposure a frame integrates.

An object's pose at time t (seconds) is its keyframed path (or its own translate and rotate
where it has none), plus ``velocity * t`` and ``spin * t``.  The camera's position and target
move the same way (velocity moves both together).  Values in the scene file are those at
t = 0.  A frame at time t shows the scene averaged over the exposure [t - shutter / fps, t].
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .. import validate as v
from ..errors import SceneError

MOTION_BLUR_METHODS = ("auto", "velocity", "camera", "reference")
MAX_MOTION_SAMPLES = 256


@dataclass(frozen=True)
class Keyframe:
    """A pose at a time.  Objects give translate and/or rotate (degrees about X, Y, Z); the
    camera gives position and/or target.  Between keyframes values are interpolated
    linearly; before the first and after the last they hold."""

    time: float
    translate: tuple[float, float, float] | None = None
    rotate: tuple[float, float, float] | None = None
    position: tuple[float, float, float] | None = None
    target: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "time", v.number(self.time, "time"))
        for f in fields(self)[1:]:
            x = getattr(self, f.name)
            if x is not None:
                object.__setattr__(self, f.name, v.vec(x, f.name))


@dataclass(frozen=True)
class Motion:
    """velocity (units per second), spin (degrees per second about X, Y, Z) and an optional
    keyframed path; all zero / empty means still."""

    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    spin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    path: tuple[Keyframe, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "velocity", v.vec(self.velocity, "velocity"))
        object.__setattr__(self, "spin", v.vec(self.spin, "spin"))
        path = []
        for i, k in enumerate(self.path):
            if isinstance(k, dict):
                names = [f.name for f in fields(Keyframe)]
                for name in k:
                    if name not in names:
                        raise SceneError(f"unknown key (expected {', '.join(names)})",
                                         f"path[{i}].{name}")
                if "time" not in k:
                    raise SceneError("missing key", f"path[{i}].time")
                try:
                    k = Keyframe(**k)
                except SceneError as exc:
                    raise exc.within(f"path[{i}]") from None
            if not isinstance(k, Keyframe):
                raise SceneError(f"expected a keyframe table, got {k!r}", f"path[{i}]")
            if path and k.time <= path[-1].time:
                raise SceneError(f"keyframe times must increase ({k.time:g} after "
                                 f"{path[-1].time:g})", f"path[{i}].time")
            path.append(k)
        object.__setattr__(self, "path", tuple(path))

    def check_keys(self, allowed: tuple[str, ...], owner: str) -> None:
        """Refuse keyframe fields the owner does not have (camera: position, target)."""
        for i, k in enumerate(self.path):
            for f in fields(k)[1:]:
                if getattr(k, f.name) is not None and f.name not in allowed:
                    raise SceneError(f"{owner} keyframes take {' and '.join(allowed)}",
                                     f"path[{i}].{f.name}")

    @property
    def still(self) -> bool:
        return not any(self.velocity) and not any(self.spin) and not self.path

    def value(self, name: str, t: float, base):
        """The keyframed value of ``name`` at t, a 3-vector (``base`` where no keyframe gives
        it: as given, where there is no path at all)."""
        if not self.path:  # (most motion: velocities and spins alone)
            return base
        keys = [(k.time, getattr(k, name)) for k in self.path if getattr(k, name) is not None]
        if not keys:
            return np.asarray(base, float)
        times = np.array([k[0] for k in keys])
        vals = np.array([k[1] for k in keys], float)
        return np.array([np.interp(t, times, vals[:, c]) for c in range(3)])


def parse_method(value, key: str = "motion_blur_method") -> str:
    return v.choice(value, key, MOTION_BLUR_METHODS)


@dataclass(frozen=True)
class Exposure:
    """The interval a frame integrates: [start, end] seconds; ``mid`` is where the frame's
    geometry is rendered for the image-space methods."""

    start: float
    end: float

    @property
    def mid(self) -> float:
        return 0.5 * (self.start + self.end)

    @property
    def length(self) -> float:
        return self.end - self.start

    def subframes(self, n: int) -> list[float]:
        """n times spread evenly over the exposure (centres of n equal slices)."""
        return [self.start + (i + 0.5) / n * self.length for i in range(n)]
