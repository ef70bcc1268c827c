"""Where a frame's time goes on the host: cProfile of N frames of a bench configuration.

    python bench/profile_frame.py full|shadow4096 [--size WxH] [--frames N]
"""

import argparse
import cProfile
import dataclasses
import pstats
import time
from pathlib import Path

import clshade

ROOT = Path(__file__).resolve().parent.parent


def scene_and_kw(which, size):
    if which == "full":
        s = clshade.load_scene(ROOT / "scenes" / "motion.toml")
        extra = [clshade.Light(type="point", position=(3.0 * (i % 3) - 3.0, 2.5, 2.0 * (i // 3)),
                               diffuse=(0.15, 0.15, 0.12)) for i in range(6)]
        s = dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=True)
                                           for lt in s.lights] + extra)
        return s, dict(width=size[0], height=size[1], shadow_filter="pcf:8", motion_blur=16)
    s = clshade.load_scene(ROOT / "scenes" / "demo.toml")
    return s, dict(width=size[0], height=size[1], shadow_map_size=4096)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("which", choices=["full", "shadow4096"])
    ap.add_argument("--size", default="3840x2160")
    ap.add_argument("--frames", type=int, default=10)
    a = ap.parse_args()
    size = tuple(int(v) for v in a.size.split("x"))
    r = clshade.Renderer()
    s, kw = scene_and_kw(a.which, size)
    r.render(s, **kw)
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


if __name__ == "__main__":
    main()
