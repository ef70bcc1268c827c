"""Small helpers the passes share."""

from __future__ import annotations

import numpy as np


def float4(v):
    """A pyopencl float4 from up to four numbers (the rest 0)."""
    import pyopencl.cltypes as ct

    a = np.zeros(4, np.float32)
    a[: len(v)] = v
    return a.view(ct.float4)[0]


def shader_inserts(settings, key: str):
    """The user shader file a kernel compiles in at its ``/* @user: KEY */`` marker."""
    path = getattr(settings, key)
    return {key: path} if path else None
