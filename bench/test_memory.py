"""Memory at the scale of real scenes: the sweep's scene (bench/test_raster_sweep.py) with
10 M triangles, one spot light casting shadows (a 2048^2 map), rendered at 1920x1080 in a
process of its own; extra_info has its peak resident memory (the high-water mark of the
process, meshes, device buffers and all: on a CPU device the buffers are host memory) beside
the 4 GiB a renderer of real scenes should fit in.

    pytest bench/test_memory.py --benchmark-json=bench/results/NAME.json
"""

import json
import subprocess
import sys
from pathlib import Path

import accuracy as acc
from test_raster_sweep import sweep_toml

ROOT = Path(__file__).resolve().parent.parent
COUNT = 100_000 if acc.QUICK else 10_000_000
SIZE = (640, 360) if acc.QUICK else (1920, 1080)
LIMIT_MIB = 4096

CHILD = r"""
import json, resource, sys, time
import clshade
s = clshade.load_scene(sys.argv[1])
r = clshade.Renderer()
img = r.render(s)
t0 = time.perf_counter()
img = r.render(s)
ms = (time.perf_counter() - t0) * 1e3
print(json.dumps(dict(triangles=sum(o.mesh.triangle_count for o in s.objects),
                      frame_ms=ms, peak_rss_mib=resource.getrusage(resource.RUSAGE_SELF)
                      .ru_maxrss / 1024, drawn=float(img.std()), device=r.device_entry.label)))
"""


def test_peak_memory(benchmark, tmp_path):
    scene = tmp_path / "sweep.toml"
    scene.write_text(sweep_toml(COUNT, SIZE, True))
    out = {}

    def run():
        p = subprocess.run([sys.executable, "-c", CHILD, str(scene)], capture_output=True,
                           text=True, cwd=ROOT, timeout=1800)
        assert p.returncode == 0, p.stderr[-2000:]
        out.update(json.loads(p.stdout.strip().splitlines()[-1]))

    benchmark.pedantic(run, rounds=1, iterations=1)
    assert out["drawn"] > 5
    benchmark.extra_info.update(target="peak memory", size=f"{SIZE[0]}x{SIZE[1]}",
                                limit_mib=LIMIT_MIB, **out)
    assert out["peak_rss_mib"] < LIMIT_MIB
