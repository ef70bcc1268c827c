"""Sequences end to end: frames rendered and written, against frames rendered alone.

    pytest bench/test_sequence.py --benchmark-json=bench/results/NAME.json
    CLSHADE_SEQ_FRAMES=96 ...       # frames a round (default: 60 on a GPU, 8 on a CPU;
                                    # through Ray four times as many)

The full frame of bench/test_targets.py (scenes/motion.toml with 8 lights, two casting
shadows with 8x8 PCF, 16-sample motion blur), at 3840x2160 on a GPU and 640x360 on a CPU,
as a sequence of frames at t = frame / fps:

- ``render_only``: each frame queued one ahead (Renderer.render_async) and read back to
  numpy, nothing written: the rate the renderer alone reaches;
- ``end_to_end[FORMAT]``: the same frames written as ``clshade render --frames`` writes them
  (clshade.apps.sequence: encoded and written by a pool of threads beside the renderer), as
  PNG (zlib level 6, Pillow's default; level 1, written for speed: unfiltered rows) or as
  unencoded .npy arrays; on a GPU each frame is read into page-locked memory
  (Renderer.host_array);
- ``ray[N]``: through Ray (clshade.apps.batch): N GPU workers (a GPU each; ``ray[2x0.5]``:
  two sharing one GPU) or, on a CPU, N CPU workers, writing PNG at level 1 over four
  times as many frames; the
  workers' start (a renderer each, the scene loaded) is inside the round, as it is for a
  user;
- ``png_encoders``: one 3840x2160 frame encoded as PNG level 1 by ISA-L and by zlib, and
  by Pillow at level 6, timed in turn.

Each row's extra_info: frames a second, and each frame's time split into render (the
device's passes), read-back, encode and write (medians over the frames).
"""

import os
import shutil
import statistics
from pathlib import Path

import accuracy as acc
import pytest

import clshade
from clshade.apps.output import frame_path
from clshade.gpu.device import is_gpu

MOTION = Path(__file__).resolve().parent.parent / "scenes" / "motion.toml"


@pytest.fixture(scope="module")
def setup(renderer, tmp_path_factory):
    gpu = is_gpu(renderer.device)
    size = (3840, 2160) if gpu and not acc.QUICK else (640, 360)
    frames = range(int(os.environ.get("CLSHADE_SEQ_FRAMES", "60" if gpu else "8")))
    if acc.QUICK:
        frames = range(3)
    text = MOTION.read_text().replace('specular = [0.2, 0.2, 0.3]\n',
                                      'specular = [0.2, 0.2, 0.3]\nshadows = true\n', 1)
    for i in range(6):  # six point lights more: 8 in all, two shadowed (the spot, the sun)
        text += (f"\n[[lights]]\ntype = \"point\"\n"
                 f"position = [{3.0 * (i % 3) - 3.0}, 2.5, {2.0 * (i // 3) - 1.0}]\n"
                 "diffuse = [0.15, 0.15, 0.12]\nspecular = [0.2, 0.2, 0.2]\n"
                 "attenuation = [1.0, 0.2, 0.05]\n")
    path = tmp_path_factory.mktemp("seq") / "full_frame.toml"
    path.write_text(text)
    scene = clshade.load_scene(path)
    assert len(scene.lights) == 8 and sum(lt.shadows for lt in scene.lights) == 2
    overrides = dict(width=size[0], height=size[1], supersample=1, shadow_filter="pcf:8",
                     motion_blur=16)
    return dict(path=path, scene=scene, frames=frames, overrides=overrides, size=size, gpu=gpu)


def _clear(d: Path) -> Path:
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    return d


def _split(timings) -> dict:
    keys = ("render_ms", "readback_ms", "encode_ms", "write_ms")
    return {k: round(statistics.median(t[k] for t in timings if k in t), 3)
            for k in keys if any(k in t for t in timings)}


def _record(benchmark, setup, kind, timings=None, n=None, **extra):
    n = n or len(setup["frames"])
    benchmark.extra_info.update(
        sequence={"kind": kind, "frames": n, "size": "{}x{}".format(*setup["size"]),
                  "frames_per_s": n / benchmark.stats.stats.median, **extra},
        split_ms=_split(timings) if timings else {})


def test_render_only(benchmark, renderer, setup):
    scene, ov, fps = setup["scene"], setup["overrides"], setup["scene"].render.fps
    out = {}
    shape = (setup["size"][1], setup["size"][0], 3)
    arrays = [renderer.host_array(shape) for _ in range(2)] if setup["gpu"] else [None] * 2

    def run():
        queued = None
        for f in setup["frames"]:
            nxt = (f, renderer.render_async(scene, arrays[f % 2], time=f / fps, **ov))
            if queued is not None:
                out[queued[0]] = queued[1].result()
            queued = nxt
        out[queued[0]] = queued[1].result()

    run()  # programs built, buffers sized
    benchmark.pedantic(run, rounds=3)
    _record(benchmark, setup, "render only")


@pytest.mark.parametrize("fmt", ["png", "png1", "npy"])
def test_end_to_end(benchmark, renderer, setup, tmp_path, fmt):
    from clshade.apps.sequence import render_sequence

    scene, ov, fps = setup["scene"], setup["overrides"], setup["scene"].render.fps
    suffix, level = (".npy", None) if fmt == "npy" else (".png", 1 if fmt == "png1" else None)
    from clshade.apps.sequence import HostArrays

    threads = min(32, os.cpu_count() or 1)
    shape = (setup["size"][1], setup["size"][0], 3)
    arrays = HostArrays(renderer.host_array) if setup["gpu"] else None  # kept across rounds
    got = {}

    def run():
        d = _clear(tmp_path / "o")
        jobs = [(f, f / fps, frame_path(d / f"f{suffix}", f)) for f in setup["frames"]]
        got["t"] = render_sequence(
            lambda t, out: renderer.render_async(scene, out, time=t, **ov),
            renderer.device_entry.label, jobs, scene.render.srgb, level, threads,
            arrays=arrays, shape=shape)

    run()
    benchmark.pedantic(run, rounds=3)
    assert len(got["t"]) == len(setup["frames"])
    _record(benchmark, setup, f"end to end ({fmt})", list(got["t"].values()),
            encode_threads=threads)


def test_png_encoders(benchmark, renderer, setup):
    """One 3840x2160 frame of the sequence (on a CPU its 640x360 frame tiled to that size)
    as PNG: level 1 compressed by ISA-L (clshade's default, python-isal) and by zlib, and
    Pillow's level 6, timed in turn round after round; their sizes in extra_info."""
    import zlib

    import numpy as np
    from test_peers import in_turn

    from clshade.apps.output import encode, fast_png_bytes

    image = renderer.render(setup["scene"], **setup["overrides"])
    h, w = (2160, 3840) if not acc.QUICK else image.shape[:2]
    big = np.ascontiguousarray(np.tile(image, (-(-h // image.shape[0]),
                                               -(-w // image.shape[1]), 1))[:h, :w])
    encoders = {"isal level 1": lambda: fast_png_bytes(big, 1),
                "zlib level 1": lambda: fast_png_bytes(big, 1, deflate=zlib.compress),
                "Pillow level 6": lambda: encode(big, ".png")}
    times = in_turn(benchmark, encoders, rounds=3 if acc.QUICK else 8)
    benchmark.extra_info.update(
        png_encoders={"size": f"{w}x{h}",
                      "bytes": {k: len(f()) for k, f in encoders.items()}},
        times=times)


RAY = [("1", 1, None)] + [("2x0.5", 2, 0.5)]  # PNG at level 1, the fast format


@pytest.mark.parametrize("name,workers,share", RAY + [("all", None, None)],
                         ids=[r[0] for r in RAY] + ["all"])
def test_ray(benchmark, renderer, setup, tmp_path, name, workers, share):
    pytest.importorskip("ray")
    import ray

    from clshade.apps.batch import render_on_ray

    if acc.QUICK:
        pytest.skip("not in the quick sweep")
    gpu = setup["gpu"]
    ray.init(include_dashboard=False, log_to_driver=False, logging_level="ERROR",
             num_cpus=None if gpu else (workers or 2))
    try:
        ngpus = int(ray.cluster_resources().get("GPU", 0)) if gpu else 0
        if name == "all" and ngpus < 2:
            pytest.skip("one GPU: no scaling to measure")
        if name == "2x0.5" and not gpu:
            pytest.skip("GPU sharing: a GPU's row")
        n = ngpus if name == "all" else workers
        g = (share or 1.0) if gpu else 0.0
        fps = setup["scene"].render.fps
        frames = range(4 * len(setup["frames"]))
        paths = {f: frame_path(tmp_path / "o" / "f.png", f) for f in frames}
        got = {}

        def run():
            _clear(tmp_path / "o")
            got["s"] = render_on_ray(setup["path"], frames, paths, fps,
                                     setup["overrides"], workers=n, gpus=g, progress=False,
                                     device=os.environ.get("CLSHADE_DEVICE"), compression=1)
            assert not got["s"].missing

        run()
        benchmark.pedantic(run, rounds=2)
    finally:
        ray.shutdown()
    s = got["s"]
    kind = {"1": "Ray, 1 worker", "2x0.5": "Ray, 2 workers sharing a GPU"}.get(
        name, f"Ray, {s.workers} workers")
    _record(benchmark, setup, kind + (" (GPU)" if gpu else " (CPU)"), s.timings,
            n=len(frames), workers=s.workers,
            gpus_per_worker=s.gpus_per_worker, chunk=s.chunk, notes=s.notes,
            devices=sorted({t["device"] for t in s.timings}))
