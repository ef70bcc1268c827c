"""Where the kernels and scenes are: beside the package in a checkout, inside it when installed."""

from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def _find(top: str, packaged: str, marker: str) -> Path:
    for d in (_HERE.parent / top, _HERE / packaged):
        if (d / marker).is_file():
            return d
    raise FileNotFoundError(f"cannot find clshade's {top}/ (looked in {_HERE.parent / top} "
                            f"and {_HERE / packaged})")


def kernel_dir() -> Path:
    return _find("kernels", "kernels_src", "clshade.h")


def scene_dir() -> Path:
    return _find("scenes", "scenes_src", "demo.toml")


def bench_dir() -> Path | None:
    """bench/ of a source checkout (the benchmarks are not installed with the package)."""
    d = _HERE.parent / "bench"
    return d if (d / "test_accuracy.py").is_file() else None
