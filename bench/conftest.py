"""Benchmark options: ``--quick`` runs a reduced sweep once per point (for CI, under two
minutes on 2 cores); results JSON records the OpenCL device, driver and versions."""

import os

import pytest


def pytest_addoption(parser):
    parser.addoption("--quick", action="store_true",
                     help="a reduced sweep, each point timed briefly (CI)")


def pytest_configure(config):
    if config.getoption("--quick"):
        os.environ["CLSHADE_BENCH_QUICK"] = "1"
        opt = config.option
        if hasattr(opt, "benchmark_max_time"):
            opt.benchmark_max_time = 0.02
            opt.benchmark_min_rounds = 1
            opt.benchmark_warmup = False


def pytest_benchmark_update_machine_info(config, machine_info):
    import numpy
    import pyopencl

    import clshade

    r = clshade.Renderer()
    d = r.device
    machine_info["opencl"] = {
        "device": r.device_entry.label, "driver_version": d.driver_version,
        "device_version": d.version, "platform_version": d.platform.version,
        "compute_units": d.max_compute_units, "global_mem_mib": d.global_mem_size >> 20}
    machine_info["versions"] = {"clshade": clshade.__version__, "pyopencl": pyopencl.VERSION_TEXT,
                                "numpy": numpy.__version__}
    machine_info["cpu_count"] = os.cpu_count()
    machine_info["quick"] = bool(config.getoption("--quick"))


def pytest_benchmark_update_commit_info(config, commit_info):
    """A copy of the tree whose .git is not the code's own (a GPU machine is sent the working
    tree) names the commit it runs in CLSHADE_COMMIT (and CLSHADE_DIRTY=1 if it has changes
    beyond it)."""
    cid = os.environ.get("CLSHADE_COMMIT")
    if cid:
        commit_info.update(id=cid, dirty=os.environ.get("CLSHADE_DIRTY") == "1",
                           time=os.environ.get("CLSHADE_COMMIT_TIME", commit_info.get("time")))


def bench_profile(renderer) -> None:
    """CLSHADE_BENCH_PROFILE ("field=value field=value", DeviceProfile fields as Python
    literals) overrides the device profile's defaults for a run, to A/B one knob."""
    import ast
    import dataclasses

    text = os.environ.get("CLSHADE_BENCH_PROFILE", "").strip()
    if text:
        fields = dict(kv.split("=", 1) for kv in text.split())
        renderer.profile = dataclasses.replace(
            renderer.profile, **{k: ast.literal_eval(v) for k, v in fields.items()})


@pytest.fixture(scope="session")
def renderer():
    import clshade

    r = clshade.Renderer()
    bench_profile(r)
    return r


def pytest_benchmark_update_json(config, benchmarks, output_json):
    import sys

    env = [f"{k}={os.environ[k]}" for k in ("CLSHADE_DEVICE", "CLSHADE_PYRENDER_PYTHON",
                                            "CLSHADE_SWEEP_MAX", "CLSHADE_SWEEP_SIZES",
                                            "CLSHADE_SEQ_FRAMES", "CLSHADE_BENCH_PROFILE")
           if os.environ.get(k)]  # what the run depends on besides its arguments
    output_json["command"] = " ".join([*env, "pytest", *sys.argv[1:]])
