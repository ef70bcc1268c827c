"""Value checks shared by the scene dataclasses and the TOML loader.

Each takes the value and the key it came from and returns the normalised value or raises a
SceneError naming that key.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .errors import SceneError


def _typename(v) -> str:
    return type(v).__name__


def number(v, key: str, *, lo: float | None = None, hi: float | None = None,
           lo_open: bool = False, hi_open: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise SceneError(f"expected a number, got {_typename(v)} {v!r}", key)
    f = float(v)
    if not math.isfinite(f):
        raise SceneError(f"expected a finite number, got {f}", key)
    if lo is not None and (f < lo or (lo_open and f == lo)):
        raise SceneError(f"must be {'>' if lo_open else '>='} {lo:g}, got {f:g}", key)
    if hi is not None and (f > hi or (hi_open and f == hi)):
        raise SceneError(f"must be {'<' if hi_open else '<='} {hi:g}, got {f:g}", key)
    return f


def integer(v, key: str, *, lo: int | None = None, hi: int | None = None) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        else:
            raise SceneError(f"expected an integer, got {_typename(v)} {v!r}", key)
    i = int(v)
    if lo is not None and i < lo:
        raise SceneError(f"must be >= {lo}, got {i}", key)
    if hi is not None and i > hi:
        raise SceneError(f"must be <= {hi}, got {i}", key)
    return i


def vec(v, key: str, n: int = 3, *, lo: float | None = None) -> tuple[float, ...]:
    if isinstance(v, (str, bytes)) or not isinstance(v, (Sequence, np.ndarray)) or len(v) != n:
        raise SceneError(f"expected a list of {n} numbers, got {v!r}", key)
    out = []
    for i, x in enumerate(v):
        if type(x) in _FLOATS and math.isfinite(x) and (lo is None or x >= lo):
            out.append(float(x))  # the common case, without number()'s key for errors
        else:
            out.append(number(x, f"{key}[{i}]", lo=lo))
    return tuple(out)


_FLOATS = (float, np.float64)


def color(v, key: str) -> tuple[float, float, float]:
    return vec(v, key, 3, lo=0.0)  # type: ignore[return-value]


def unit_direction(v, key: str) -> tuple[float, float, float]:
    d = vec(v, key)
    n = math.sqrt(sum(x * x for x in d))
    if n < 1e-12:
        raise SceneError("direction has zero length", key)
    return (d[0] / n, d[1] / n, d[2] / n)


def choice(v, key: str, options: Sequence[str]) -> str:
    if not isinstance(v, str) or v not in options:
        raise SceneError(f"expected one of {', '.join(options)}, got {v!r}", key)
    return v


def boolean(v, key: str) -> bool:
    if not isinstance(v, bool):
        raise SceneError(f"expected true or false, got {v!r}", key)
    return v


def size(text: str, key: str = "--size") -> tuple[int, int]:
    """Parse 'WxH'."""
    parts = text.lower().split("x") if isinstance(text, str) else []
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise SceneError(f"expected WIDTHxHEIGHT such as 640x360, got {text!r}", key)
    return int(parts[0]), int(parts[1])
