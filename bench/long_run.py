"""A long sequence through the command line, watching its memory: ``clshade render --frames``
of N frames in a process of its own, its resident memory (VmRSS) sampled as the frames
appear.  Growth is measured from the end of the first thousand frames (caches and pools
warm) to the last, per thousand frames.

    python bench/long_run.py [--frames 10000] [--size 64x36] [--scene motion] [--json OUT]

The JSON (kept in bench/results/long/) is what docs/benchmarks.md quotes, by
``python bench/report.py --docs``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def rss_kib(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def device() -> str:
    """The OpenCL device the run used, as `clshade info` names it."""
    p = subprocess.run([sys.executable, "-m", "clshade", "info"], capture_output=True,
                       text=True)
    line = next((ln for ln in p.stdout.splitlines() if ln.startswith("clshade uses")), "")
    return line.split(": ", 1)[-1].rsplit(" (", 1)[0] or "?"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10000)
    ap.add_argument("--size", default="64x36")
    ap.add_argument("--scene", default="motion")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()  # the code that runs: as it starts
    with tempfile.TemporaryDirectory() as d:
        cmd = [sys.executable, "-m", "clshade", "render", a.scene, "--size", a.size,
               "--frames", f"0:{a.frames - 1}", "-o", str(Path(d) / "f_#####.png")]
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        samples = []  # (frames written, RSS KiB)
        while p.poll() is None:
            rss = rss_kib(p.pid)
            done = sum(1 for _ in Path(d).glob("f_*.png"))
            if rss is not None:
                samples.append((done, rss))
            time.sleep(0.5)
        wall = time.perf_counter() - t0
        written = sum(1 for _ in Path(d).glob("f_*.png"))
    if p.returncode != 0 or written != a.frames:
        print(f"the run failed: exit {p.returncode}, {written} of {a.frames} frames",
              file=sys.stderr)
        return 1
    warm = [s for s in samples if s[0] >= min(1000, a.frames // 10)]
    (f0, r0), (f1, r1) = warm[0], warm[-1]
    per_k = (r1 - r0) / max(f1 - f0, 1) * 1000
    out = {"frames": a.frames, "size": a.size, "scene": a.scene, "wall_s": round(wall, 1),
           "rss_kib_after_warmup": r0, "rss_kib_at_end": r1, "frames_measured": f1 - f0,
           "growth_kib_per_1000_frames": round(per_k, 1), "samples": samples,
           "device": device(),
           "command": " ".join(["python", "bench/long_run.py", *sys.argv[1:]]),
           "datetime": datetime.datetime.now(datetime.UTC).isoformat(),
           "commit": commit}
    print(f"{a.frames} frames in {wall:.0f} s; RSS {r0 / 1024:.1f} MiB after {f0} frames, "
          f"{r1 / 1024:.1f} MiB after {f1}: {per_k:.0f} KiB per 1000 frames")
    if a.json:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
