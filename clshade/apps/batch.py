"""Frame ranges on a Ray cluster: ``clshade render SCENE --frames A:B -o OUT --ray [ADDRESS]``.

The frames are cut into chunks and handed to workers, Ray actors that each hold a renderer
(its OpenCL context and programs, built once) for their whole life.  A GPU worker asks Ray
for a GPU (``gpus`` of one: a fraction lets several share a card) and opens the OpenCL
device at that GPU's PCI address (clshade.gpu.pci); a CPU worker opens the device named.
Inside a worker each chunk's frames are queued one ahead on the device
(Renderer.render_async) and encoded and written by a pool of threads, and a worker takes a
second chunk while the first one's last frames are being written.

Every frame is written to a temporary file beside its output and renamed into place, so a
file that exists is complete.  A rerun skips those; the frames of a chunk whose worker dies
are given to a new worker (up to ``retries`` times), and a dead worker's temporaries are
removed once their frames exist; the summary counts rendered, skipped and retried frames,
and the exit status is non-zero when any frame is missing at the end.

Fault injection for tests: with $CLSHADE_FAULT_KILL_FRAME=N and $CLSHADE_FAULT_MARKER=PATH,
the first worker to reach frame N (while PATH does not exist) creates PATH and dies.
"""

from __future__ import annotations

import glob
import json
import math
import os
import platform
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ClshadeError, ClusterError, SceneError
from ..gpu.device import is_gpu, pick_device
from .output import Progress, write_atomic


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


class FrameWorker:
    """One worker's renderer and what it renders: a Ray actor (see render_on_ray).
    ``device``: the OpenCL device of a CPU worker, and a GPU worker's fallback; ``gpu``:
    whether Ray gave it a GPU, whose OpenCL device it opens."""

    def __init__(self, device: str | None, gpu: bool, profile: dict | None = None) -> None:
        self.device, self.gpu, self.profile = device, gpu, profile
        self.renderer = None
        self.note: str | None = None  # how the device was found, where not by PCI address
        self.scenes: dict = {}
        self.lock = threading.Lock()  # one chunk renders at a time; another may be writing
        self.arrays = None  # page-locked arrays frames are read into (a GPU), kept

    def _open(self):
        if self.renderer is None:
            from ..renderer import Renderer

            spec = self.device
            if self.gpu:
                import ray

                from ..gpu.pci import device_for_gpu

                ids = [str(i) for i in ray.get_gpu_ids()]
                if ids:
                    entry, self.note = device_for_gpu(ids[0], self.device)
                    spec = f"{entry.platform_index}:{entry.device_index}"
                else:
                    self.note = "Ray gave this worker no GPU id"
            self.renderer = Renderer(device=spec)
            if self.profile:  # DeviceProfile fields the user chose (--raster-path)
                import dataclasses

                self.renderer.profile = dataclasses.replace(self.renderer.profile,
                                                            **self.profile)
        return self.renderer

    def render(self, scene_path: str, jobs: list, overrides: dict,
               compression: int | None, threads: int) -> dict:
        """Render ``jobs`` ((frame, time, output path) each) of the scene file, skipping
        frames whose file exists; returns each frame's timings, in milliseconds: render (the
        device's passes), readback (the image's copy), encode and write."""
        from ..scene.loader import load_scene
        from .sequence import HostArrays, render_sequence

        t0 = time.perf_counter()
        with self.lock:
            r = self._open()
            if scene_path not in self.scenes:
                self.scenes[scene_path] = load_scene(scene_path)
        scene = self.scenes[scene_path]
        st = r.settings(scene, **overrides)
        label = r.device_entry.label
        present = sum(Path(out).exists() for _, _, out in jobs)
        # the lock is held while frames render, not while the last ones are written: the
        # worker's other chunk renders meanwhile
        if self.arrays is None and is_gpu(r.device):
            self.arrays = HostArrays(r.host_array)
        timings = render_sequence(
            lambda t, out: r.render_async(scene, out, time=t, **overrides), label, jobs, st.srgb,
            compression, threads, skip_existing=True, before=_fault, lock=self.lock,
            arrays=self.arrays, shape=(st.height, st.width, 3))
        return {"timings": [timings[f] for f in sorted(timings)], "skipped": present,
                "note": self.note, "device": label,
                "worker": f"{platform.node()}:{os.getpid()}",
                "wall_s": time.perf_counter() - t0}


def _fault(frame: int) -> None:
    kill = os.environ.get("CLSHADE_FAULT_KILL_FRAME")
    marker = os.environ.get("CLSHADE_FAULT_MARKER")
    if kill is not None and marker and int(kill) == frame and not Path(marker).exists():
        Path(marker).write_text(str(os.getpid()))
        os._exit(1)  # the worker dies mid-chunk


@dataclass
class Summary:
    rendered: int = 0
    skipped: int = 0
    retried: int = 0
    missing: list[int] = field(default_factory=list)
    timings: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # how GPU workers found their devices
    workers: int = 0
    gpus_per_worker: float = 0.0
    chunk: int = 1
    wall_s: float = 0.0

    def line(self) -> str:
        return (f"{self.rendered} rendered, {self.skipped} skipped (already complete), "
                f"{self.retried} retried, {len(self.missing)} missing")


#: a GPU worker's share of its GPU by default: two workers a GPU, each a process of its own
#: (one renders while the other's Python encodes and queues): 4K sequences through two
#: workers sharing the H200 came 1.4 times as fast as through one
#: (bench/results/gpu-h200-sequence.json, the ray[2x0.5] and ray[1] rows)
GPU_SHARE = 0.5


def _wants_gpus(device: str | None, cluster: dict) -> float:
    """A worker's GPUs when not given: GPU_SHARE where the cluster has GPUs and the device
    named (or the default) is a GPU here, else 0 (CPU workers)."""
    if not cluster.get("GPU"):
        return 0.0
    try:
        return GPU_SHARE if is_gpu(pick_device(device).device) else 0.0
    except ClshadeError:  # no OpenCL here (a head node without drivers): the cluster's GPUs
        return GPU_SHARE


def _remove_temporaries(paths) -> None:
    """A dead worker's half-written temporaries (clshade.apps.output.temporary_beside),
    removed where the frame they were for now exists."""
    for p in paths:
        if p.exists():
            for tmp in p.parent.glob(f".{glob.escape(p.name)}.*{glob.escape(p.suffix)}"):
                tmp.unlink(missing_ok=True)


def render_on_ray(scene_path: str | Path, frames, paths: dict[int, Path], fps: float,
                  overrides: dict, address: str | None = None, device: str | None = None,
                  retries: int = 3, progress: bool = True, workers: int | None = None,
                  compression: int | None = None, gpus: float | None = None,
                  chunk: int | None = None, threads: int | None = None,
                  local_gpus: int | None = None, profile: dict | None = None) -> Summary:
    """Render ``frames`` (frame -> output path in ``paths``) at t = frame / fps on Ray.

    address      a cluster ('HOST:PORT', 'ray://HOST:PORT', 'auto'); None: a local one of
                 ``workers`` CPUs (and ``local_gpus`` GPUs: None, those Ray finds)
    device       the OpenCL device of CPU workers (index, P:D or part of a name)
    gpus         GPUs a worker asks for (0.5: two share one); None: GPU_SHARE (two workers
                 a GPU) where the cluster has GPUs and ``device`` is a GPU here, else 0
                 (CPU workers)
    workers      also the number of workers (default: the cluster's CPUs, or its GPUs
                 divided by ``gpus``)
    chunk        frames given to a worker at a time (None: about a quarter of each
                 worker's share, at most 16)
    threads      threads encoding and writing frames in each worker (None: up to 32)
    profile      DeviceProfile fields every worker's renderer takes (raster_path())
    compression  PNGs' zlib level"""
    ray = ray_module()
    started = False
    if not ray.is_initialized():
        if address not in (None, "auto"):
            probe(address)  # Ray itself retries an unreachable address for minutes, loudly
        env = {k: v for k, v in os.environ.items()
               if k.startswith(("CLSHADE_", "OCL_", "POCL_", "PYOPENCL_"))}
        ray.init(address=address, num_cpus=workers if address is None else None,
                 num_gpus=local_gpus if address is None else None,
                 include_dashboard=False, log_to_driver=False, logging_level="ERROR",
                 runtime_env={"env_vars": env} if env else None)
        started = True
    t_start = time.perf_counter()
    summary = Summary()
    todo = []
    for f in frames:
        if paths[f].exists():
            summary.skipped += 1
        else:
            todo.append(f)
    # a file by its absolute path (workers start elsewhere); a bundled scene by its name
    scene_path = str(Path(scene_path).resolve()) if Path(scene_path).exists() else str(scene_path)
    actors: list = []
    try:
        cluster = ray.cluster_resources()
        g = _wants_gpus(device, cluster) if gpus is None else float(gpus)
        if g > 0 and not cluster.get("GPU"):
            raise SceneError(f"the Ray cluster has no GPUs for workers of {g:g} GPU",
                             "--ray-gpus")
        slots = (int(cluster.get("GPU", 0) / g + 1e-9) if g > 0
                 else int(cluster.get("CPU", 1)))
        if slots < 1:
            raise SceneError(f"the Ray cluster's {cluster.get('GPU', 0):g} GPUs hold no worker "
                             f"of {g:g} GPUs", "--ray-gpus")
        n = max(1, min(slots, workers or slots, len(todo) or 1))
        size = chunk or max(1, min(16, math.ceil(len(todo) / (4 * n))))
        summary.workers, summary.gpus_per_worker, summary.chunk = n, g, size
        nthreads = threads or min(32, os.cpu_count() or 1)
        actor_class = ray.remote(FrameWorker).options(
            num_cpus=1, num_gpus=g, max_concurrency=2, max_restarts=0)

        def new_actor():
            return actor_class.remote(device, g > 0, profile)

        queue = deque((todo[i:i + size], 0) for i in range(0, len(todo), size))
        running: dict = {}
        actors = [new_actor() for _ in range(n)]

        def feed(k: int) -> None:
            if queue:
                part, attempt = queue.popleft()
                jobs = [(f, f / fps, str(paths[f])) for f in part]
                ref = actors[k].render.remote(scene_path, jobs, overrides, compression,
                                              nthreads)
                running[ref] = (k, actors[k], part, attempt)

        def top_up(k: int) -> None:  # two chunks a worker: one renders, one is written
            while queue and sum(v[1] is actors[k] for v in running.values()) < 2:
                feed(k)

        for k in range(n):  # (one each first, so every worker starts at once)
            feed(k)
        for k in range(n):
            top_up(k)
        done = 0
        bar = Progress(len(todo), enabled=progress)
        died = (ray.exceptions.RayActorError, ray.exceptions.WorkerCrashedError,
                ray.exceptions.NodeDiedError, ray.exceptions.ObjectLostError)
        while running:
            ready, _ = ray.wait(list(running), num_returns=1)
            ref = ready[0]
            k, actor, part, attempt = running.pop(ref)
            try:
                res = ray.get(ref)
            except ray.exceptions.RayTaskError as exc:
                cause = getattr(exc, "cause", None)
                if isinstance(cause, ClshadeError):
                    raise cause from None  # bad input or a bad shader: the same on any retry
                if not isinstance(exc, died):
                    raise
                res = None
            except died:
                res = None
            if res is not None:
                summary.timings.extend(res["timings"])
                summary.rendered += len(res["timings"])
                done += len(part)
                if res["note"] and res["note"] not in summary.notes:
                    summary.notes.append(res["note"])
                top_up(k)
            else:  # the worker died: what it wrote stays, the rest goes to a new worker
                rest = [f for f in part if not paths[f].exists()]
                summary.rendered += len(part) - len(rest)
                done += len(part) - len(rest)
                if actors[k] is actor:  # (its other chunk fails too: one replacement)
                    ray.kill(actor, no_restart=True)
                    actors[k] = new_actor()
                if rest and attempt < retries:
                    summary.retried += len(rest)
                    queue.appendleft((rest, attempt + 1))
                else:
                    done += len(rest)
                top_up(k)
            bar.update(done, "frames on Ray")
        if todo:
            bar.close()
    finally:
        for a in actors:
            try:
                ray.kill(a, no_restart=True)
            except Exception:  # noqa: BLE001  (already gone)
                pass
        if started:
            ray.shutdown()
    _remove_temporaries(paths[f] for f in todo)
    summary.missing = [f for f in frames if not paths[f].exists()]
    summary.wall_s = time.perf_counter() - t_start
    return summary


def write_timings(summary: Summary, path: Path, command: str) -> None:
    """Per-frame timings in pytest-benchmark's JSON layout (one 'benchmark' per frame)."""
    benches = [{"name": f"frame_{t['frame']:05d}", "fullname": f"frame {t['frame']}",
                "stats": {"median": t["ms"] / 1e3, "mean": t["ms"] / 1e3, "min": t["ms"] / 1e3,
                          "max": t["ms"] / 1e3, "rounds": 1},
                "extra_info": {k: t[k] for k in ("worker", "device", "render_ms",
                                                 "readback_ms", "encode_ms", "write_ms",
                                                 "stages_ms") if k in t}}
               for t in sorted(summary.timings, key=lambda t: t["frame"])]
    data = {"machine_info": {"node": platform.node(), "python": platform.python_version()},
            "commit_info": {}, "command": command, "benchmarks": benches,
            "summary": {"rendered": summary.rendered, "skipped": summary.skipped,
                        "retried": summary.retried, "missing": summary.missing,
                        "workers": summary.workers, "gpus_per_worker": summary.gpus_per_worker,
                        "chunk": summary.chunk, "wall_s": round(summary.wall_s, 3),
                        "notes": summary.notes}}
    write_atomic(json.dumps(data, indent=1).encode(), path)
