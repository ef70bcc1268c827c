"""The resolve (kernels/resolve.cl): the supersample box filter, the background where no
surface is, optional sRGB encoding, and the float and 8-bit images."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..frame.graph import Pass
from .common import float4


@dataclass(eq=False)
class ResolvePass(Pass):
    banded = True

    def encode(self, fc) -> None:
        st = fc.settings
        no = st.width * st.height
        blurred = "blurred" in self.reads
        final = fc.buf("blurred" if blurred else "color")
        out_f = fc.buf("out_f", 12 * no)
        out, after = fc.image_target(3 * no)
        fc.check("out_u8")  # the image (image_target picks its buffer)
        offset, size = fc.rows(st.width)
        ev = fc.launch("resolve.cl", "resolve", size, fc.local(size[0]), final,
                       fc.buf("gb_obj"), float4(st.background), np.int32(1 if blurred else 0),
                       np.int32(fc.ss), np.int32(1 if st.srgb else 0), np.int32(st.width),
                       out_f, out, wait_for=after, offset=offset if fc.band else None)
        fc.set_image(out, ev)


def resolve_pass(settings, blurred: bool) -> ResolvePass:
    ss = settings.supersample
    return ResolvePass("resolve", "resolve.cl", ("resolve",),
                       f"{ss}x{ss} supersampling, {'sRGB' if settings.srgb else 'linear'}",
                       reads=("blurred" if blurred else "color", "gb_obj"),
                       writes=("out_f", "out_u8"))
