"""Kernels for other pipelines: the Python entry point, the reference page, and an example
that runs clshade's blur kernel in its own context and matches clshade bit for bit."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pyopencl as cl
import pytest

import clshade
import clshade.kernels as K

ROOT = Path(__file__).resolve().parent.parent


def test_build_in_your_own_context(renderer):
    ctx = cl.Context([renderer.device])
    prg = K.build(ctx, "vertex.cl")
    k = cl.Kernel(prg, "transform_vertices")
    q = cl.CommandQueue(ctx)
    # one vertex through an identity model-view and projection
    xf = np.zeros(1, K.OBJECT_XFORM)
    xf["modelview"] = np.eye(4).reshape(16)
    xf["normal"] = np.eye(4).reshape(16)
    mf = cl.mem_flags

    def buf(a):
        return cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=np.ascontiguousarray(a))

    pos = np.array([[1.0, 2.0, -3.0, 1.0]], np.float32)
    outs = [cl.Buffer(ctx, mf.WRITE_ONLY, 16) for _ in range(3)]
    k(q, (1,), None, buf(pos), buf(np.array([[0, 0, 1, 0]], np.float32)),
      buf(np.zeros(1, np.uint32)), buf(xf), buf(K.mat4(np.eye(4))), *outs, np.uint32(1),
      np.float32(0.0))
    clip = np.empty(4, np.float32)
    cl.enqueue_copy(q, clip, outs[2])
    assert np.allclose(clip, [1, 2, -3, 1])
    assert "camera_blur" in K.entry_points("motion.cl") and "clshade.h" in K.files()
    with pytest.raises(clshade.KernelBuildError, match="motion.cl|clshade.h"):
        K.build(ctx, "motion.cl", {"float4": "nonsense("})


def test_packers_fill_the_documented_structs():
    lights = [clshade.Light(type="spot", position=(0, 4, 0), direction=(0, -1, 0),
                            inner_cone=20, outer_cone=30)]
    view = np.eye(4)
    packed = K.pack_lights(lights, view)
    assert packed.dtype == K.LIGHT and packed.dtype.itemsize == 144
    assert np.allclose(packed[0]["spot"][:2], np.cos(np.radians([20, 30])))
    mats = K.pack_materials([clshade.Material(shininess=7.0)])
    assert mats[0]["params"][0] == 7.0


def test_reference_page_is_current():
    p = subprocess.run([sys.executable, "-m", "clshade.kernels", "--reference", "--check",
                        str(ROOT / "docs" / "kernels.md")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    text = (ROOT / "docs" / "kernels.md").read_text()
    for name in K.files():
        assert f"## {name}" in text
    assert f"Kernel ABI version {K.ABI_VERSION}" in text


@pytest.mark.parametrize("example,says", [
    ("camera_blur.py", "bit for bit equal to clshade's frame: True"),
    ("pcf_shading.py", "bit for bit equal to clshade's samples: True")])
def test_python_examples_match_clshade_bit_for_bit(tmp_path, example, says):
    out = tmp_path / "out.png"
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / example), str(out)],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, (p.stdout + p.stderr)[-2000:]
    assert says in p.stdout
    assert out.is_file()


def test_every_kernel_has_its_scalar_argument_types(renderer):
    """The renderer sets each kernel's scalar argument dtypes (a launch then packs scalars
    directly); the types parsed from the source cover every argument of every kernel, and
    its pointers and by-value arguments are where the device says they are."""
    from clshade.paths import kernel_dir
    from clshade.gpu.programs import scalar_arg_dtypes

    for f in K.files():
        if not f.endswith(".cl"):
            continue
        prg = K.build(renderer.ctx, f)
        for entry in K.entry_points(f):
            dtypes = scalar_arg_dtypes((kernel_dir() / f).read_text(), entry)
            k = cl.Kernel(prg, entry)
            assert dtypes is not None and len(dtypes) == k.num_args, (f, entry)
            k.set_scalar_arg_dtypes(dtypes)
    assert scalar_arg_dtypes("__kernel void k(__global float *a, const int n, Foo f) {}",
                             "k") is None  # an unknown by-value type: left to pyopencl
    assert scalar_arg_dtypes("__kernel void k(const uint n, __local float *t) {}", "k") == [
        np.dtype(np.uint32), None]
