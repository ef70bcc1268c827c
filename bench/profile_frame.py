"""Where a frame's time goes: cProfile of N frames of a bench configuration, or (--timeline)
one frame's host timeline, each kernel's enqueue time after render() began, beside the
kernels' own device times and the span from the first kernel's start to the last's end.

    python bench/profile_frame.py full|full1m|demo|shadow4096 [--size WxH] [--frames N]
                                  [--timeline] [--host-array] [--untimed]

full1m is the full frame with its ball of 1.05 M triangles (bench/test_targets.py's
full_scene_1m); --untimed turns the renderer's pass times off (Renderer.pass_times).

A frame whose first kernel is enqueued late waits on the host; one whose device span is much
longer than its kernels' sum waits between kernels (on syncs or uploads).
"""

import argparse
import collections
import cProfile
import dataclasses
import pstats
import time
from pathlib import Path

import clshade
from clshade.gpu.context import GpuContext
from clshade.renderer import Renderer

ROOT = Path(__file__).resolve().parent.parent


def scene_and_kw(which, size):
    if which == "full1m":
        s, kw = scene_and_kw("full", size)
        objs = [dataclasses.replace(o, mesh=clshade.sphere(0.5, 1024, 512))
                if o.name == "ball" else o for o in s.objects]
        return dataclasses.replace(s, objects=objs), kw
    if which == "full":
        s = clshade.load_scene(ROOT / "scenes" / "motion.toml")
        extra = [clshade.Light(type="point", position=(3.0 * (i % 3) - 3.0, 2.5, 2.0 * (i // 3)),
                               diffuse=(0.15, 0.15, 0.12)) for i in range(6)]
        s = dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=True)
                                           for lt in s.lights] + extra)
        return s, dict(width=size[0], height=size[1], shadow_filter="pcf:8", motion_blur=16)
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    if which == "demo":  # the peers' scene: the spot light shadowed, PCF 4x4
        s = dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=lt.type == "spot")
                                           for lt in s.lights])
        return s, dict(width=size[0], height=size[1], supersample=1, shadow_filter="pcf:4")
    return s, dict(width=size[0], height=size[1], shadow_map_size=4096)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("which", choices=["full", "full1m", "demo", "shadow4096"])
    ap.add_argument("--size", default="3840x2160")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--timeline", action="store_true",
                    help="one frame's host timeline and per-kernel device times")
    ap.add_argument("--host-array", action="store_true",
                    help="read the image into a page-locked Renderer.host_array()")
    ap.add_argument("--untimed", action="store_true", help="pass times off")
    a = ap.parse_args()
    size = tuple(int(v) for v in a.size.split("x"))
    r = clshade.Renderer()
    r.pass_times = not a.untimed
    s, kw = scene_and_kw(a.which, size)
    if a.host_array:
        kw["out"] = r.host_array((size[1], size[0], 3))
    r.render(s, **kw)
    if a.timeline:
        timeline(r, s, kw)
        return
    t0 = time.perf_counter()
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(a.frames):
        r.render(s, **kw)
    prof.disable()
    ms = (time.perf_counter() - t0) / a.frames * 1e3
    print(f"{a.which} {a.size}: {ms:.2f} ms per frame on {r.device_entry.label}")
    for st in r.stages:
        print(" ", st)
    pstats.Stats(prof).sort_stats("tottime").print_stats(18)


def timeline(r: Renderer, s, kw) -> None:
    marks, t0 = [], [0.0]
    fetch = GpuContext.kernel

    class Marked:  # the kernel, its launches' enqueue times noted
        def __init__(self, k, entry):
            self.k, self.entry = k, entry

        def __call__(self, *a, **k2):
            ev = self.k(*a, **k2)
            marks.append((self.entry, (time.perf_counter() - t0[0]) * 1e3, ev))
            return ev

        def __getattr__(self, name):
            return getattr(self.k, name)

    def kernel(self, name, entry, *args, **kwargs):
        return Marked(fetch(self, name, entry, *args, **kwargs), entry)

    GpuContext.kernel = kernel
    try:
        for _ in range(3):  # the last of three frames
            marks.clear()
            t0[0] = time.perf_counter()
            r.render(s, **kw)
            total = (time.perf_counter() - t0[0]) * 1e3
    finally:
        GpuContext.kernel = fetch
    print(f"frame {total:.2f} ms on {r.device_entry.label}; kernels enqueued at (ms):")
    print("  " + " ".join(f"{e}@{t:.2f}" for e, t, _ in marks))
    device = collections.defaultdict(float)
    for e, _, ev in marks:
        device[e] += (ev.profile.end - ev.profile.start) * 1e-6
    span = (max(ev.profile.end for *_, ev in marks)
            - min(ev.profile.start for *_, ev in marks)) * 1e-6
    print(f"device: kernels {sum(device.values()):.2f} ms within a span of {span:.2f} ms")
    for e, v in sorted(device.items(), key=lambda kv: -kv[1]):
        print(f"  {e:20s} {v:8.3f} ms")


if __name__ == "__main__":
    main()
