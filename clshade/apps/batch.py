"""Frame ranges on a Ray cluster: ``clshade render SCENE --frames A:B -o OUT --ray [ADDRESS]``.

Each frame is a Ray task.  A worker process builds its OpenCL context and programs once (the
Renderer is cached in the worker) and renders the frames it is given; every frame is written
to a temporary file beside its output and renamed into place, so a file that exists is
complete.  A rerun skips those; a task whose worker dies is submitted again (up to
``retries`` times); the summary counts rendered, skipped and retried frames, and the exit
status is non-zero when any frame is missing at the end.

Fault injection for tests: with $CLSHADE_FAULT_KILL_FRAME=N and $CLSHADE_FAULT_MARKER=PATH,
the first attempt at frame N (while PATH does not exist) creates PATH and kills its worker.
"""

from __future__ import annotations

import json
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ClshadeError, ClusterError, SceneError
from .output import Progress

_WORKER: dict = {}  # per worker process: the Renderer and the scenes it loaded


def ray_module(needed_by: str = "render_on_ray()"):
    """The ray package, or a SceneError saying how to install it (``needed_by``: what asked,
    '--ray' from the command line)."""
    try:
        import ray
    except ImportError:
        raise SceneError(f"{needed_by} needs Ray (pip install 'clshade[ray]' or pip install "
                         "ray)") from None
    return ray


def probe(address: str, timeout: float = 5.0) -> None:
    """A ClusterError unless something answers at a Ray address ('HOST:PORT' of the head's
    GCS, default port 6379, or 'ray://HOST:PORT' of its client server, default 10001)."""
    import socket

    client = address.startswith("ray://")
    hostport = address[len("ray://"):] if client else address
    host, _, port = hostport.rpartition(":") if ":" in hostport else (hostport, "", "")
    if not port.isdigit():
        host, port = hostport, "10001" if client else "6379"
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ClusterError(f"cannot reach a Ray cluster at {address}: {reason.lower()} "
                           f"(host {host}, port {port})") from None


def render_frame_file(scene_path: str, frame: int, t: float, out: str, overrides: dict,
                      device: str | None, compression: int | None = None) -> dict:
    """Render frame ``frame`` (scene time t) of the scene file to ``out``; runs in a worker."""
    from ..renderer import Renderer
    from ..scene.loader import load_scene
    from .output import save_atomic

    kill = os.environ.get("CLSHADE_FAULT_KILL_FRAME")
    marker = os.environ.get("CLSHADE_FAULT_MARKER")
    if kill is not None and marker and int(kill) == frame and not Path(marker).exists():
        Path(marker).write_text(str(os.getpid()))
        os._exit(1)  # the worker dies mid-task
    if "renderer" not in _WORKER:
        _WORKER["renderer"] = Renderer(device=device)
        _WORKER["scenes"] = {}
    r = _WORKER["renderer"]
    scenes = _WORKER["scenes"]
    if scene_path not in scenes:
        scenes[scene_path] = load_scene(scene_path)
    t0 = time.perf_counter()
    f = r.render_frame(scenes[scene_path], want_linear=False, time=t, **overrides)
    ms = (time.perf_counter() - t0) * 1e3
    srgb = r.settings(scenes[scene_path], **overrides).srgb
    save_atomic(f.image, Path(out), srgb, compression)  # tagged as the command line does
    return {"frame": frame, "ms": ms, "worker": f"{platform.node()}:{os.getpid()}",
            "stages_ms": {s.name: round(s.ms, 3) for s in f.stages}}


@dataclass
class Summary:
    rendered: int = 0
    skipped: int = 0
    retried: int = 0
    missing: list[int] = field(default_factory=list)
    timings: list[dict] = field(default_factory=list)

    def line(self) -> str:
        return (f"{self.rendered} rendered, {self.skipped} skipped (already complete), "
                f"{self.retried} retried, {len(self.missing)} missing")


def render_on_ray(scene_path: str | Path, frames, paths: dict[int, Path], fps: float,
                  overrides: dict, address: str | None = None, device: str | None = None,
                  retries: int = 3, progress: bool = True, workers: int | None = None,
                  compression: int | None = None) -> Summary:
    """Render ``frames`` (frame -> output path in ``paths``) at t = frame / fps on Ray; a local
    cluster (``workers`` CPUs) when ``address`` is None; ``compression``: PNGs' zlib level."""
    ray = ray_module()
    started = False
    if not ray.is_initialized() and address not in (None, "auto"):
        probe(address)  # Ray itself retries an unreachable address for minutes, loudly
        env = {k: v for k, v in os.environ.items()
               if k.startswith(("CLSHADE_", "OCL_", "POCL_", "PYOPENCL_"))}
        ray.init(address=address, num_cpus=workers if address is None else None,
                 include_dashboard=False, log_to_driver=False, logging_level="ERROR",
                 runtime_env={"env_vars": env} if env else None)
        started = True
    task = ray.remote(max_retries=0, num_cpus=1)(render_frame_file)
    summary = Summary()
    todo = []
    for f in frames:
        if paths[f].exists():
            summary.skipped += 1
        else:
            todo.append(f)
    # a file by its absolute path (workers start elsewhere); a bundled scene by its name
    scene_path = str(Path(scene_path).resolve()) if Path(scene_path).exists() else str(scene_path)

    def submit(f):
        return task.remote(scene_path, f, f / fps, str(paths[f]), overrides, device,
                           compression)

    pending = {submit(f): (f, 0) for f in todo}
    done = 0
    bar = Progress(len(todo), enabled=progress)
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            ref = ready[0]
            f, attempt = pending.pop(ref)
            try:
                summary.timings.append(ray.get(ref))
                summary.rendered += 1
                done += 1
            except ray.exceptions.RayTaskError as exc:
                cause = getattr(exc, "cause", None)
                if isinstance(cause, ClshadeError):
                    raise cause from None  # bad input or a bad shader: the same on any retry
                raise
            except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError,
                    ray.exceptions.ObjectLostError):
                if attempt < retries:
                    summary.retried += 1
                    pending[submit(f)] = (f, attempt + 1)
                else:
                    done += 1
            bar.update(done, "frames on Ray")
        if todo:
            bar.close()
    finally:
        if started:
            ray.shutdown()
    summary.missing = [f for f in frames if not paths[f].exists()]
    return summary


def write_timings(summary: Summary, path: Path, command: str) -> None:
    """Per-frame timings in pytest-benchmark's JSON layout (one 'benchmark' per frame)."""
    benches = [{"name": f"frame_{t['frame']:05d}", "fullname": f"frame {t['frame']}",
                "stats": {"median": t["ms"] / 1e3, "mean": t["ms"] / 1e3, "min": t["ms"] / 1e3,
                          "max": t["ms"] / 1e3, "rounds": 1},
                "extra_info": {"worker": t["worker"], "stages_ms": t["stages_ms"]}}
               for t in sorted(summary.timings, key=lambda t: t["frame"])]
    data = {"machine_info": {"node": platform.node(), "python": platform.python_version()},
            "commit_info": {}, "command": command, "benchmarks": benches,
            "summary": {"rendered": summary.rendered, "skipped": summary.skipped,
                        "retried": summary.retried, "missing": summary.missing}}
    path.write_text(json.dumps(data, indent=1))
