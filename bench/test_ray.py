"""Frames per second of a sequence rendered on a local Ray cluster with 1 and 2 workers
(scenes/motion.toml, 24 frames at 320x180, 16-sample blur), against the same frames rendered
in one process (the peer).  Each round renders every frame again (outputs are cleared)."""

import importlib.util
import shutil
from pathlib import Path

import accuracy as acc
import pytest

import clshade
from clshade.apps.output import frame_path

SCENE = Path(__file__).resolve().parent.parent / "scenes" / "motion.toml"
FRAMES = range(24)
pytestmark = pytest.mark.skipif(acc.QUICK or importlib.util.find_spec("ray") is None,
                                reason="needs ray; not in the quick sweep")


def _clear(d: Path):
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)


def test_one_process(benchmark, renderer, tmp_path):
    from clshade.apps.output import save_atomic

    scene = clshade.load_scene(SCENE)

    def run():
        _clear(tmp_path / "o")
        for f in FRAMES:
            save_atomic(renderer.render(scene, width=320, height=180, time=f / 30.0),
                        frame_path(tmp_path / "o" / "f.png", f))

    benchmark.pedantic(run, rounds=3, warmup_rounds=1)
    benchmark.extra_info["frames_per_s"] = len(FRAMES) / benchmark.stats.stats.median


@pytest.mark.parametrize("workers", [1, 2])
def test_ray_workers(benchmark, tmp_path, workers):
    import ray

    from clshade.apps.batch import render_on_ray

    ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
             logging_level="ERROR")
    try:
        paths = {f: frame_path(tmp_path / "o" / "f.png", f) for f in FRAMES}

        def run():
            _clear(tmp_path / "o")
            s = render_on_ray(SCENE, FRAMES, paths, 30.0, {"width": 320, "height": 180},
                              progress=False)
            assert not s.missing

        benchmark.pedantic(run, rounds=3, warmup_rounds=1)
    finally:
        ray.shutdown()
    benchmark.extra_info.update(workers=workers,
                                frames_per_s=len(FRAMES) / benchmark.stats.stats.median)
