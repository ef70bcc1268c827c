"""Shadow filters and map sizes: the settings a scene gives its shadows, parsed and checked.

Filter codes are clshade.codes.SHADOW_FILTER (shadow.h's SHADOW_FILTER values).
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import validate as v
from ..codes import SHADOW_FILTER
from ..errors import SceneError

MAX_MAP = 8192
PCSS_MAX_RADIUS = 32.0  # texels: the largest blocker search and filter radius (shadow.h)
_ALIASES = {"pcf4": "pcf:2", "pcf16": "pcf:4", "pcf64": "pcf:8", "bilinear": "bilinear:1",
            "disk": "disk:16", "pcss": "pcss:32"}
_TAP_RANGE = {"pcf": (1, 16), "bilinear": (1, 8), "disk": (4, 128), "pcss": (4, 128)}


@dataclass(frozen=True)
class ShadowFilter:
    """A parsed shadow filter: kind (hard, pcf, bilinear, disk, pcss) and its tap count
    (K of a K x K grid for pcf and bilinear, N disk taps for disk and pcss)."""

    kind: str
    taps: int

    @property
    def code(self) -> int:
        return SHADOW_FILTER[self.kind]

    def reach(self, radius: float) -> float:
        """How far (texels) the filter reads from the centre texel."""
        if self.kind == "hard":
            return 1.0
        if self.kind in ("pcf", "bilinear"):
            return self.taps / 2 + 1.0
        if self.kind == "disk":
            return radius + 1.0
        return PCSS_MAX_RADIUS + 1.0

    def __str__(self) -> str:
        return "hard" if self.kind == "hard" else f"{self.kind}:{self.taps}"


def filter_of(text: str) -> ShadowFilter:
    kind, _, n = text.partition(":")
    return ShadowFilter(kind, int(n) if n else 1)


def parse_filter(value, key: str = "shadow_filter") -> str:
    """Validate a filter name and return its canonical form ('pcf16' -> 'pcf:4')."""
    if not isinstance(value, str):
        raise SceneError(f"expected a filter name, got {value!r}", key)
    text = _ALIASES.get(value.strip().lower(), value.strip().lower())
    if text == "hard":
        return text
    kind, sep, n = text.partition(":")
    if kind not in _TAP_RANGE or not sep:
        raise SceneError(f"unknown shadow filter {value!r} (expected hard, pcf4, pcf16, pcf64, "
                         "pcf:K, bilinear, bilinear:K, disk, disk:N, pcss or pcss:N)", key)
    lo, hi = _TAP_RANGE[kind]
    if not n.isdigit() or not lo <= int(n) <= hi:
        raise SceneError(f"shadow filter {value!r}: the number after ':' must be an integer "
                         f"from {lo} to {hi}", key)
    return f"{kind}:{int(n)}"


def parse_map_size(value, key: str = "shadow_map_size") -> tuple[int, int]:
    """A square size (integer) or 'WxH' / [W, H]; 4 .. 8192 texels per axis."""
    if isinstance(value, str):
        t = value.strip().lower()
        size = (int(t), int(t)) if t.isdigit() else v.size(t, key)
    elif isinstance(value, (list, tuple)):
        if len(value) != 2:
            raise SceneError(f"expected N, 'WxH' or [W, H], got {value!r}", key)
        size = (v.integer(value[0], f"{key}[0]"), v.integer(value[1], f"{key}[1]"))
    else:
        n = v.integer(value, key)
        size = (n, n)
    for n in size:
        if not 4 <= n <= MAX_MAP:
            raise SceneError(f"shadow maps are 4 to {MAX_MAP} texels per axis, got {n}", key)
    return size
