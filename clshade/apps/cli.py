"""The command line: ``clshade render``, ``figures``, ``bench`` and ``info``.

Expected failures (bad scene, bad option, no device) print one line on stderr and exit 2;
an image is written to a temporary file beside the output and renamed into place, so a
failed render never leaves a partial file and never touches an existing one.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from ..errors import ClshadeError, OutputError, SceneError
from .output import (
    Progress,
    exr_module,
    frame_path,
    png16_bytes,
    png_bytes,
    public,
    save_atomic,
    temporary_beside,
    video_writer_module,
)

#: exit statuses: 0 done; 1 a Ray run finished with frames missing; 2 bad input (a scene,
#: mesh, shader or option, or a device that cannot do what was asked); 3 a result could not
#: be written (the disk: read-only, full, gone); 4 a Ray cluster could not be reached;
#: 70 clshade's own bug; 130 interrupted
EXIT_BAD_INPUT = 2
EXIT_OUTPUT = 3
EXIT_CLUSTER = 4
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm")
FLOAT_SUFFIXES = (".npy", ".exr")  # the float32 image the 8-bit one is rounded from
VIDEO_SUFFIXES = (".mp4",)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, not usage + error
        sys.stderr.write(f"clshade: {message}\n")
        raise SystemExit(EXIT_BAD_INPUT)


def _parser() -> argparse.ArgumentParser:
    from ..scene.animation import MOTION_BLUR_METHODS
    from ..scene.model import CULL_MODES, SHADING_MODES
    from ..version import __version__

    p = _Parser(prog="clshade", description="A renderer written as OpenCL kernels.")
    p.add_argument("--version", action="version", version=f"clshade {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")

    r = sub.add_parser("render", help="render a scene file to an image")
    r.add_argument("scene", nargs="?", help="scene file (TOML); default: the demo scene")
    r.add_argument("-o", "--output", default="render.png",
                   help="output image (default render.png): .png (tagged sRGB or linear), "
                   ".jpg, ..., .npy (float32, the values before rounding), '-' (PNG to "
                   "standard output), or with --frames numbered files or an .mp4")
    r.add_argument("--size", help="WIDTHxHEIGHT, e.g. 1280x720 (default: the scene's)")
    r.add_argument("--shading", choices=SHADING_MODES, help="shading mode")
    r.add_argument("--supersample", type=int, metavar="S", help="S x S samples per pixel")
    r.add_argument("--bit-depth", type=int, choices=(8, 16), default=8,
                   help="bits a channel of a PNG (default 8; 16 from the float image)")
    r.add_argument("--srgb", action=argparse.BooleanOptionalAction, default=None,
                   help="sRGB-encode the output (--no-srgb: linear values, whatever the "
                   "scene says)")
    r.add_argument("--cull", choices=CULL_MODES, help="face culling")
    r.add_argument("--shadow-filter", metavar="F",
                   help="hard, pcf4, pcf16, pcf64, pcf:K, bilinear[:K], disk[:N], pcss[:N]")
    r.add_argument("--shadow-map-size", metavar="N|WxH", help="default shadow-map resolution")
    r.add_argument("--texture-filter", metavar="F",
                   help="nearest, bilinear, trilinear (default), anisotropic[:N]")
    r.add_argument("--time", type=float, metavar="T", help="scene time in seconds (default 0)")
    r.add_argument("--motion-blur", type=int, metavar="N",
                   help="motion-blur samples (0 = off)")
    r.add_argument("--shutter", type=float, metavar="S",
                   help="fraction of the frame interval the shutter is open, 0 .. 1")
    r.add_argument("--fps", type=float, metavar="F", help="frames per second")
    r.add_argument("--motion-blur-method", choices=MOTION_BLUR_METHODS,
                   help="auto, velocity (McGuire 2012), camera (the thesis), reference")
    r.add_argument("--motion-blur-reference", type=int, metavar="N",
                   help="the ground truth: average N sub-frames over the exposure")
    r.add_argument("--png-compression", type=int, metavar="0-9",
                   help="zlib level of 8-bit PNGs: 1 fastest (ISA-L where installed), 0 "
                   "uncompressed, 9 smallest (default 6)")
    r.add_argument("--encode-threads", type=int, metavar="N",
                   help="--frames: threads encoding and writing frames beside the renderer "
                   "(in each Ray worker with --ray; default: the CPU count, at most 32)")
    r.add_argument("--frames", metavar="A:B",
                   help="render frames A..B (inclusive) at t = frame / fps to numbered files "
                   "(OUT_0001.png, or OUT with #### in it; .npy: each frame's 8-bit image "
                   "as an array, unencoded) or to an .mp4")
    r.add_argument("--ray", nargs="?", const="local", metavar="ADDRESS",
                   help="render the --frames range as tasks on a Ray cluster (a local one "
                   "when no address is given); needs clshade[ray]")
    r.add_argument("--ray-workers", type=int, metavar="N",
                   help="workers: the local Ray cluster's CPUs, and at most N workers on any "
                   "cluster (default: one a CPU, or two a GPU with GPU workers)")
    r.add_argument("--ray-gpus", type=float, metavar="G",
                   help="GPUs each Ray worker asks for (1: a GPU each; 0: CPU workers; "
                   "default 0.5, two workers sharing each GPU, where the cluster has GPUs "
                   "and --device is a GPU, else 0)")
    r.add_argument("--ray-chunk", type=int, metavar="N",
                   help="frames handed to a Ray worker at a time (default: about a quarter "
                   "of each worker's share, at most 16)")
    r.add_argument("--timings", metavar="FILE",
                   help="with --frames: write per-frame timings, in pytest-benchmark's JSON "
                   "(render, read-back, encode and write of each frame)")
    r.add_argument("--raster-path", metavar="PATH",
                   help="auto (the device's choice, default), binned (every triangle through "
                   "the screen tiles) or small[:N] (triangles under N px a side by atomics, "
                   "N default 16): the same image either way")
    r.add_argument("--device", help="OpenCL device: index, P:D, or part of a name "
                   "(default: $CLSHADE_DEVICE, else PoCL's CPU device)")
    r.add_argument("--explain", action="store_true",
                   help="print the stages that ran, their kernels, specialisation and times")

    f = sub.add_parser("figures", help="regenerate the thesis's figures and clshade's own")
    f.add_argument("--out", default="figures", help="output folder (default ./figures)")
    f.add_argument("--size", default="480x270", help="each panel's WIDTHxHEIGHT (default 480x270)")
    f.add_argument("--supersample", type=int, default=2, metavar="S",
                   help="S x S samples per pixel (default 2)")
    f.add_argument("--only", nargs="+", metavar="NAME", help="just these figures")
    f.add_argument("--list", action="store_true", help="list the figures and exit")
    f.add_argument("--device", help="OpenCL device, as for render")

    bn = sub.add_parser("bench", help="run the benchmarks (pytest-benchmark) and report "
                        "accuracy against time")
    bn.add_argument("--quick", action="store_true",
                    help="the reduced sweep CI runs (under two minutes on 2 cores)")
    bn.add_argument("--json", metavar="FILE", help="keep the results (pytest-benchmark JSON)")
    bn.add_argument("--report", metavar="DIR",
                    help="write the table (accuracy.md) and picture (accuracy.png) here")
    bn.add_argument("-k", metavar="EXPR", help="only benchmarks matching (pytest -k)")
    bn.add_argument("--device", help="OpenCL device, as for render")

    i = sub.add_parser("info", help="list OpenCL platforms and devices")
    i.add_argument("--device", help="show which device this choice picks")
    return p


def _frames(text: str) -> range:
    a, sep, b = text.partition(":")
    if not sep or not a.strip().lstrip("-").isdigit() or not b.strip().lstrip("-").isdigit():
        raise SceneError(f"expected FIRST:LAST frame numbers such as 1:48, got {text!r}",
                         "--frames")
    first, last = int(a), int(b)
    if last < first:
        raise SceneError(f"the last frame ({last}) comes before the first ({first})",
                         "--frames")
    if last - first >= 100000:
        raise SceneError(f"at most 100000 frames, got {last - first + 1}", "--frames")
    return range(first, last + 1)


def _output(args) -> tuple[Path, bool, range | None, bool]:
    """The output the options name, checked before anything renders: (path, to standard
    output, the frame range, a video)."""
    to_stdout = args.output == "-"
    output = Path("stdout.png" if to_stdout else args.output)
    frames = _frames(args.frames) if args.frames is not None else None
    if to_stdout and (frames is not None or args.ray is not None):
        raise SceneError("standard output takes one image: give a file name with --frames",
                         "-o -")
    video = output.suffix.lower() in VIDEO_SUFFIXES
    if video and frames is None:
        raise SceneError("a video needs a frame range (--frames A:B)", f"-o {output}")
    kinds = IMAGE_SUFFIXES + FLOAT_SUFFIXES + VIDEO_SUFFIXES
    if output.suffix.lower() not in kinds:
        raise SceneError(f"unsupported image type {output.suffix!r} "
                         f"(expected {', '.join(kinds)}, or - for standard output)",
                         f"-o {output}")
    if output.suffix.lower() == ".exr" and frames is not None:
        raise SceneError(f"--frames writes images, arrays or a video; {output.suffix} takes "
                         "one frame", f"-o {output}")
    if args.bit_depth == 16 and output.suffix.lower() != ".png" and not to_stdout:
        raise SceneError("16 bits a channel are for PNG output", "--bit-depth")
    if args.bit_depth == 16 and (frames is not None or args.ray is not None):
        raise SceneError("16-bit PNGs are written one frame at a time (no --frames)",
                         "--bit-depth")
    if args.png_compression is not None and not 0 <= args.png_compression <= 9:
        raise SceneError(f"expected 0 .. 9, got {args.png_compression}", "--png-compression")
    if args.png_compression is not None and output.suffix.lower() != ".png":
        raise SceneError("applies to PNG output", "--png-compression")
    if args.encode_threads is not None and (frames is None
                                            or not 1 <= args.encode_threads <= 64):
        raise SceneError("takes 1 .. 64 threads, with --frames", "--encode-threads")
    if not to_stdout and not output.parent.is_dir():
        raise SceneError(f"folder {output.parent} does not exist", f"-o {output}")
    if output.is_dir():
        raise SceneError("is a folder", f"-o {output}")
    if video:
        video_writer_module()  # fail before rendering anything
    if output.suffix.lower() == ".exr":
        exr_module()
        if args.srgb:
            raise SceneError("an EXR holds linear values: leave --srgb out", "--srgb")
    return output, to_stdout, frames, video


def _write_one(args, renderer, scene, overrides, frame, output: Path, to_stdout: bool) -> int:
    """The single frame written: to the file (image or .npy) or standard output."""
    srgb = renderer.settings(scene, **overrides).srgb
    deep = args.bit_depth == 16
    if to_stdout:
        sys.stdout.buffer.write(png16_bytes(frame.linear, srgb) if deep
                                else png_bytes(frame.image, srgb))
        sys.stdout.buffer.flush()
    else:
        as_float = output.suffix.lower() in FLOAT_SUFFIXES or deep
        save_atomic(frame.linear if as_float else frame.image, output, srgb,
                    args.png_compression)
    if args.explain:
        _explain(renderer, frame, sys.stderr if to_stdout else sys.stdout, scene.notes)
    h, w = frame.image.shape[:2]
    print(f"wrote {'standard output' if to_stdout else output} ({w}x{h})",
          file=sys.stderr if to_stdout else sys.stdout)
    return 0


def _render(args) -> int:
    from .. import validate
    from ..paths import scene_dir
    from ..renderer import Renderer
    from ..scene.animation import MAX_MOTION_SAMPLES
    from ..scene.loader import load_scene

    output, to_stdout, frames, video = _output(args)
    width = height = None
    if args.size is not None:
        width, height = validate.size(args.size)
    motion_blur, method = args.motion_blur, args.motion_blur_method
    if args.motion_blur_reference is not None:
        if method not in (None, "reference") or motion_blur is not None:
            raise SceneError("give either --motion-blur-reference N or --motion-blur and "
                             "--motion-blur-method", "--motion-blur-reference")
        if not 1 <= args.motion_blur_reference <= MAX_MOTION_SAMPLES:
            raise SceneError(f"expected 1 .. {MAX_MOTION_SAMPLES} sub-frames, got "
                             f"{args.motion_blur_reference}", "--motion-blur-reference")
        motion_blur, method = args.motion_blur_reference, "reference"
    for flag, value in (("--ray-workers", args.ray_workers), ("--ray-gpus", args.ray_gpus),
                        ("--ray-chunk", args.ray_chunk)):
        if value is not None and args.ray is None:
            raise SceneError("applies to Ray runs only: add --ray (and --frames A:B)", flag)
    if args.timings is not None and frames is None:
        raise SceneError("times a sequence: add --frames A:B", "--timings")
    if args.ray_gpus is not None and not 0 <= args.ray_gpus <= 64:
        raise SceneError(f"expected 0 .. 64 GPUs a worker, got {args.ray_gpus:g}", "--ray-gpus")
    if args.ray_chunk is not None and not 1 <= args.ray_chunk <= 100000:
        raise SceneError(f"expected at least 1 frame, got {args.ray_chunk}", "--ray-chunk")
    path_fields = None
    if args.raster_path is not None:
        from ..raster.rasterizer import raster_path

        try:
            path_fields = raster_path(args.raster_path)
        except ValueError as exc:
            raise SceneError(str(exc), "--raster-path") from None
    scene_file = args.scene if args.scene else scene_dir() / "demo.toml"
    scene = load_scene(scene_file)
    for note in scene.notes:  # what the scene's files hold that is not drawn: never silence
        print(f"clshade: warning: {note}", file=sys.stderr)
    args.scene_file = str(scene_file)
    if args.ray is not None:  # Ray's workers build their own renderers
        from .batch import ray_module

        if frames is None:
            raise SceneError("--ray renders a frame range: give --frames A:B", "--ray")
        if video:
            raise SceneError("--ray writes numbered images, not a video", f"-o {output}")
        if args.ray_workers is not None and args.ray_workers < 1:
            raise SceneError(f"expected at least 1, got {args.ray_workers}", "--ray-workers")
        ray_module("--ray")
        renderer = None
    else:
        renderer = Renderer(device=args.device)
        if path_fields:
            import dataclasses

            renderer.profile = dataclasses.replace(renderer.profile, **path_fields)
    args.path_fields = path_fields
    overrides = dict(width=width, height=height, shading=args.shading,
                     supersample=args.supersample, srgb=args.srgb, cull=args.cull,
                     shadow_filter=args.shadow_filter, shadow_map_size=args.shadow_map_size,
                     time=args.time, motion_blur=motion_blur, shutter=args.shutter,
                     fps=args.fps, motion_blur_method=method,
                     texture_filter=args.texture_filter)

    def render(**extra):
        try:
            return renderer.render_frame(scene, **{"want_linear": False, **overrides, **extra})
        except SceneError as exc:  # an override was out of range
            key = (exc.key or "").replace("_", "-")
            flag = {"width": "--size", "height": "--size"}.get(key, f"--{key}")
            if args.motion_blur_reference is not None and key == "motion-blur":
                flag = "--motion-blur-reference"
            raise SceneError(exc.message, flag) from None

    if args.ray is not None:
        return _ray(args, scene, frames, output, video, overrides)
    if frames is not None:
        return _sequence(args, renderer, scene, render, frames, output, video, overrides)
    if output.suffix.lower() == ".exr":
        overrides["srgb"] = False  # EXR's values are linear, whatever the scene says
    frame = render(want_linear=output.suffix.lower() in FLOAT_SUFFIXES or args.bit_depth == 16)
    return _write_one(args, renderer, scene, overrides, frame, output, to_stdout)


def _ray(args, scene, frames, output: Path, video: bool, overrides: dict) -> int:
    from .batch import render_on_ray, write_timings

    if args.time is not None:
        raise SceneError("--frames sets each frame's time; leave --time out", "--time")
    import dataclasses

    # settings are checked here, once, rather than in every task
    try:
        dataclasses.replace(scene.render, **{k: v for k, v in overrides.items() if v is not None})
    except SceneError as exc:
        raise SceneError(exc.message, f"--{(exc.key or '').replace('_', '-')}") from None
    fps = args.fps if args.fps is not None else scene.render.fps
    paths = {f: frame_path(output, f) for f in frames}
    summary = render_on_ray(args.scene_file, frames, paths, fps,
                            {k: v for k, v in overrides.items() if v is not None},
                            address=None if args.ray == "local" else args.ray,
                            device=args.device, progress=True, workers=args.ray_workers,
                            compression=args.png_compression, gpus=args.ray_gpus,
                            chunk=args.ray_chunk, threads=args.encode_threads,
                            profile=args.path_fields)
    for note in summary.notes:  # how GPU workers found their devices, where not by PCI
        sys.stderr.write(f"clshade: warning: {note}\n")
    if args.timings:
        write_timings(summary, Path(args.timings), " ".join(sys.argv))
    print(f"frames {frames[0]}..{frames[-1]}: {summary.line()}")
    kind = (f"{summary.gpus_per_worker:g} GPU each" if summary.gpus_per_worker
            else "CPU workers")
    rate = summary.rendered / summary.wall_s if summary.wall_s and summary.rendered else 0.0
    print(f"on Ray: {summary.workers} workers ({kind}), chunks of {summary.chunk} frames, "
          f"{rate:.1f} frames/s")
    if summary.missing:
        sys.stderr.write(f"clshade: frames missing: {summary.missing[:20]}\n")
        return 1
    return 0


def _explain(renderer, frame, file=None, notes=()) -> None:
    print(f"device: {renderer.device_entry.label}", file=file)
    for note in notes:
        print(f"not used: {note}", file=file)
    for s in frame.stages:
        print(s, file=file)
    print(f"{'total':<10} {sum(s.ms for s in frame.stages):9.3f} ms", file=file)


def _sequence(args, renderer, scene, render, frames: range, output: Path, video: bool,
              overrides: dict) -> int:
    """Frames first..last at t = frame / fps, each written as soon as it is done (so an
    interrupted sequence keeps its finished frames), with a progress bar on stderr."""
    from .sequence import HostArrays, render_sequence

    fps = args.fps if args.fps is not None else scene.render.fps
    srgb = args.srgb if args.srgb is not None else scene.render.srgb
    if args.time is not None:
        raise SceneError("--frames sets each frame's time; leave --time out", "--time")
    writer = None
    tmp = None
    if video:
        import numpy as np

        tmp = temporary_beside(output, ".mp4")
    bar = Progress(len(frames))

    def to_video(f, image):
        nonlocal writer
        try:
            if writer is None:
                h, w = image.shape[:2]
                writer = video_writer_module().write_frames(
                    tmp, (w, h), fps=fps, macro_block_size=1, quality=8)
                writer.send(None)
            writer.send(np.ascontiguousarray(image))
        except (OSError, RuntimeError) as exc:  # ffmpeg gone: the disk, most likely
            raise OutputError(f"cannot write {output}: {exc}".splitlines()[0]) from None

    def on_frame(k, f, pending):
        if args.explain and k == 1:
            _explain(renderer, pending, notes=scene.notes)
        bar.update(k, f"frame {f}")

    t_start = time.perf_counter()
    try:
        from ..gpu.device import is_gpu

        try:
            size = renderer.settings(scene, **{k: v for k, v in overrides.items()
                                               if v is not None})
        except SceneError:  # (the first frame's render says which option, and stops)
            size = None
        gpu = is_gpu(renderer.device) and size is not None
        timings = render_sequence(
            lambda t, out: render(time=t, wait=False, out=out), renderer.device_entry.label,
            [(f, f / fps, frame_path(output, f)) for f in frames], srgb,
            args.png_compression, args.encode_threads or min(32, os.cpu_count() or 1),
            sink=to_video if video else None, on_frame=on_frame,
            arrays=HostArrays(renderer.host_array) if gpu and not video else None,
            shape=(size.height, size.width, 3) if size is not None else None)
        bar.close()
        if video:
            try:
                writer.close()
                writer = None
                public(tmp)
                os.replace(tmp, output)
            except (OSError, RuntimeError) as exc:
                raise OutputError(f"cannot write {output}: {exc}".splitlines()[0]) from None
            tmp = None
    finally:
        bar.close()  # the bar's line ends before any message that follows
        if writer is not None:
            writer.close()
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
    if args.timings:
        from .batch import Summary, write_timings

        summary = Summary(rendered=len(frames), timings=list(timings.values()), workers=1,
                          wall_s=time.perf_counter() - t_start)
        write_timings(summary, Path(args.timings), " ".join(sys.argv))
    where = output if video else frame_path(output, frames[0]).name + " .. " + \
        frame_path(output, frames[-1]).name
    print(f"wrote {len(frames)} frames: {where}")
    return 0


def _figures(args) -> int:
    from .. import validate
    from ..renderer import Renderer
    from .figures import FIGURES, make_figures

    if args.list:
        for fig in FIGURES.values():
            where = f"scenes/{fig.scene}" if fig.scene else "benchmark results"
            print(f"{fig.name:<20} {fig.caption}  [{where}]")
        return 0
    size = validate.size(args.size, "--size")
    if not all(16 <= n <= 4096 for n in size):
        raise SceneError(f"panels are 16 to 4096 pixels a side, got {args.size}", "--size")
    unknown = [n for n in args.only or [] if n not in FIGURES]
    if unknown:
        raise SceneError(f"unknown figure {unknown[0]!r} (clshade figures --list names them)",
                         "--only")
    if not 1 <= args.supersample <= 8:
        raise SceneError(f"expected 1 .. 8, got {args.supersample}", "--supersample")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise SceneError("is not a folder", f"--out {out}")
    written = make_figures(out, size, args.only, Renderer(device=args.device),
                           progress=sys.stderr.isatty(), supersample=args.supersample)
    print(f"wrote {len(written)} figures to {out}")
    return 0


def _bench(args) -> int:
    import subprocess

    from ..paths import bench_dir

    bench = bench_dir()
    if bench is None:
        raise SceneError("the benchmarks live in a source checkout's bench/ folder, which this "
                         "installation does not have (clone the repository)", "bench")
    for flag, value in (("--json", args.json), ("--report", args.report)):
        if value and not Path(value).resolve().parent.is_dir():
            raise SceneError(f"folder {Path(value).resolve().parent} does not exist",
                             f"{flag} {value}")
    env = dict(os.environ)
    if args.device:
        env["CLSHADE_DEVICE"] = args.device
    json_path = args.json or (tempfile.mkstemp(suffix=".json")[1] if args.report else None)
    cmd = [sys.executable, "-m", "pytest", str(bench), "-q", "-p", "no:cacheprovider",
           "--benchmark-columns=median,iqr,rounds"]
    if args.quick:
        cmd.append("--quick")
    if args.k:
        cmd += ["-k", args.k]
    if json_path:
        cmd.append(f"--benchmark-json={json_path}")
    code = subprocess.call(cmd, env=env, cwd=bench.parent)
    if code == 0 and args.report:
        out = Path(args.report)
        out.mkdir(parents=True, exist_ok=True)
        code = subprocess.call([sys.executable, str(bench / "report.py"), json_path,
                                "--md", str(out / "accuracy.md"), "--png",
                                str(out / "accuracy.png")], cwd=bench.parent)
        if code == 0:
            print(f"wrote {out / 'accuracy.md'} and {out / 'accuracy.png'}")
    return code


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:  # bare 'clshade': what it can do
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        if args.command == "info":
            from ..errors import DeviceError
            from ..gpu.device import describe, pick_device

            try:  # the list is printed either way; the status says whether the choice works
                pick_device(args.device)
                status = 0
            except DeviceError:
                status = EXIT_BAD_INPUT
            print(describe(args.device))
            return status
        if args.command == "figures":
            return _figures(args)
        if args.command == "bench":
            return _bench(args)
        return _render(args)
    except ClshadeError as exc:
        sys.stderr.write(f"clshade: {exc}\n")
        return exc.exit_code
    except KeyboardInterrupt:
        sys.stderr.write("clshade: interrupted\n")
        return EXIT_INTERRUPTED
    except Exception:  # noqa: BLE001  (not the user's doing: clshade's own bug)
        import traceback

        traceback.print_exc()
        sys.stderr.write("clshade: internal error: the traceback above is a bug in clshade, "
                         "not in your input; please report it with the command that ran\n")
        return EXIT_INTERNAL


if __name__ == "__main__":
    raise SystemExit(main())
