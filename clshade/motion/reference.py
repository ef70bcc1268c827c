"""Ground truth for the image-space blurs: the exposure as the mean of whole sub-frames
rendered at evenly spread times (the accumulation buffer's method, Haeberli & Akeley 1990)."""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from ..frame.executor import FrameSpec
from ..frame.graph import Pass
from ..frame.results import Frame


@dataclass(eq=False)
class AveragePass(Pass):
    """The host's mean of the sub-frames' linear images, then sRGB and 8 bits (no kernel:
    render_reference runs it)."""

    def encode(self, fc) -> None:
        raise AssertionError("the average runs on the host, in render_reference()")


def average_pass(settings, span: str) -> AveragePass:
    return AveragePass("average", "host", ("mean",),
                       f"{settings.motion_blur} sub-frames over the {span}, "
                       f"{'sRGB' if settings.srgb else 'linear'} 8-bit output on the host",
                       reads=("out_f",), writes=("out_u8",))


def render_reference(executor, spec: FrameSpec, plan: list) -> Frame:
    """Render ``plan`` (ending in an AveragePass) as motion_blur sub-frames and average them;
    the G-buffer and shadow maps, if asked for, are the middle sub-frame's."""
    st, mp = spec.settings, spec.motion
    sub = dataclasses.replace(st, motion_blur=0, srgb=False)
    times = mp.exposure.subframes(st.motion_blur)
    middle = min(range(len(times)), key=lambda i: abs(times[i] - mp.exposure.mid))
    static = [p for p in plan if not isinstance(p, AveragePass)]
    ms = dict.fromkeys((p.name for p in plan), 0.0)
    acc, keep, launches = None, None, []
    for i, t in enumerate(times):
        outputs = {"linear"} | (spec.outputs - {"linear", "image"} if i == middle else set())
        sub_plan = [dataclasses.replace(p) for p in static]
        f = executor.render(FrameSpec(spec.source.at(t), spec.source, sub, mp, t,
                                      frozenset(outputs)), sub_plan)
        for p in sub_plan:
            ms[p.name] += p.ms
        launches += f.launches
        t0 = time.perf_counter()
        acc = f.linear.astype(np.float64) if acc is None else acc + f.linear
        ms["average"] += (time.perf_counter() - t0) * 1e3
        if i == middle:
            keep = f
    lin = (acc / len(times)).astype(np.float32)
    if st.srgb:
        lin = np.where(lin <= 0.0031308, 12.92 * lin,
                       1.055 * np.power(lin, 1 / 2.4) - 0.055).astype(np.float32)
    lin = np.clip(lin, 0.0, 1.0)
    img = np.rint(lin * 255.0).astype(np.uint8)
    if spec.out is not None:
        spec.out[...] = img
        img = spec.out
    for p in plan:
        p.ms = ms[p.name]
    executor.stages = plan
    return Frame(img, lin, plan, keep.gbuffer, keep.shadow_maps, launches)
