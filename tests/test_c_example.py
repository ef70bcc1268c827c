"""examples/c: the motion-blur kernel driven from C (gcc, the system's OpenCL loader), on a
frame's buffers clshade wrote out; its output matches clshade's own frame bit for bit."""

import glob
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import clshade
import clshade.kernels as K
from clshade.paths import kernel_dir
from clshade.kernels import blur_tile

ROOT = Path(__file__).resolve().parent.parent
W, H, SAMPLES = 160, 90, 16


def _cl_header() -> bool:
    return any(Path(d, "CL", "cl.h").is_file() for d in ("/usr/include", "/usr/local/include"))


pytestmark = pytest.mark.skipif(
    shutil.which("cc") is None or not _cl_header(),
    reason="needs a C compiler and OpenCL headers (Debian: gcc ocl-icd-opencl-dev)")


def _env(tmp_path):
    """The system loader finds Debian's ICDs in /etc/OpenCL/vendors; otherwise give it a
    vendors folder naming the PoCL that came from PyPI with pyopencl."""
    env = dict(os.environ)
    if not glob.glob("/etc/OpenCL/vendors/*.icd"):
        import pyopencl

        libs = glob.glob(str(Path(pyopencl.__file__).parent / ".libs" / "libpocl*.so*"))
        if libs:
            vendors = tmp_path / "vendors"
            vendors.mkdir(exist_ok=True)
            (vendors / "pocl.icd").write_text(libs[0] + "\n")
            env["OCL_ICD_VENDORS"] = str(vendors)
    return env


def test_c_example_matches_clshade_bit_for_bit(tmp_path, renderer):
    exe = tmp_path / "camera_blur"
    build = subprocess.run(["cc", "-O2", "-Wall", "-o", str(exe),
                            str(ROOT / "examples" / "c" / "camera_blur.c"), "-lOpenCL"],
                           capture_output=True, text=True)
    assert build.returncode == 0, build.stderr

    scene = clshade.load_scene(ROOT / "scenes" / "motion.toml")
    settings = dict(width=W, height=H, supersample=1, srgb=False, shadow_map_size=512)
    ex = renderer.settings(scene, **settings).exposure
    mid = scene.at(ex.mid)
    g = renderer.gbuffer(mid, **settings, motion_blur=0)
    colour = np.zeros((H, W, 4), np.float32)
    colour[..., :3] = g.color
    d = tmp_path / "in"
    d.mkdir()
    colour.tofile(d / "color.f32")
    g.object.astype(np.int32).tofile(d / "obj.i32")
    g.depth.astype(np.float32).tofile(d / "depth.f32")
    K.reprojection(mid.camera, scene.at(ex.start).camera, scene.at(ex.end).camera,
                   W / H).tofile(d / "reproject.f32")
    bg = scene.render.background
    (d / "params.txt").write_text(f"{W} {H} {SAMPLES} {2 * blur_tile(W, H)} "
                                  f"{bg[0]!r} {bg[1]!r} {bg[2]!r} {kernel_dir()}\n")

    run = subprocess.run([str(exe), str(d), str(tmp_path / "out")], capture_output=True,
                         text=True, env=_env(tmp_path), timeout=300)
    assert run.returncode == 0, run.stderr
    got = np.fromfile(tmp_path / "out.f32", np.float32).reshape(H, W, 3)
    want = renderer.render_float(scene, **settings, motion_blur=SAMPLES,
                                 motion_blur_method="camera")
    assert np.array_equal(got, want), f"max difference {np.abs(got - want).max()}"
    assert (tmp_path / "out.ppm").read_bytes().startswith(f"P6\n{W} {H}\n255\n".encode())


def test_c_example_reports_bad_input(tmp_path):
    exe = tmp_path / "camera_blur"
    subprocess.run(["cc", "-O2", "-o", str(exe), str(ROOT / "examples" / "c" / "camera_blur.c"),
                    "-lOpenCL"], check=True)
    run = subprocess.run([str(exe), str(tmp_path / "missing"), str(tmp_path / "o")],
                         capture_output=True, text=True, env=_env(tmp_path))
    assert run.returncode == 1 and "cannot open" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
