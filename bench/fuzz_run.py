"""A long run of tests/test_fuzz.py (mutated scene and mesh files), kept as a result.

    python bench/fuzz_run.py [--examples 1500] [--json OUT]

Runs the fuzz tests with CLSHADE_FUZZ_EXAMPLES examples each and records how many ran and
whether every one ended cleanly (bench/results/long/; docs/robustness.md quotes it, by
``python bench/report.py --docs``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TESTS = ["test_mutated_scene_files", "test_mutated_mesh_files"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=1500)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    env = dict(os.environ, CLSHADE_FUZZ_EXAMPLES=str(a.examples))
    commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip()  # the code that runs: as it starts
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        "tests/test_fuzz.py", "-k", " or ".join(TESTS)],
                       cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    passed = p.returncode == 0
    out = {"examples_per_test": a.examples, "tests": TESTS, "passed": passed,
           "wall_s": round(wall, 1), "summary": (p.stdout.strip().splitlines() or [""])[-1],
           "command": " ".join(["python", "bench/fuzz_run.py", *sys.argv[1:]]),
           "datetime": datetime.datetime.now(datetime.UTC).isoformat(),
           "commit": commit}
    print(f"{a.examples} examples x {len(TESTS)} tests in {wall:.0f} s: "
          f"{'all clean' if passed else 'FAILED'}")
    if not passed:
        print(p.stdout[-3000:], file=sys.stderr)
    if a.json:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0 if passed else 1


if __name__ == "__main__":
    raise SystemExit(main())
