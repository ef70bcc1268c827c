"""clshade.h's inline maths (f_exp2, f_log2, dot3, length3, cross3, f_clamp, f_smoothstep
...), which the kernels use instead of OpenCL builtins that a CPU driver may leave as calls:
against numpy in float64, and the same with CLSHADE_LIBRARY_MATH=1 (the builtins, as under
Oclgrind)."""

import numpy as np
import pytest

from clshade.gpu import programs

SRC = r"""
#include "lighting.h"
__kernel void scalar(__global const float *x, __global float *out, const int n)
{
    const int i = get_global_id(0);
    if (i >= n)
        return;
    const float v = x[i];
    out[8 * i + 0] = v > 0.0f ? f_log2(v) : 0.0f;
    out[8 * i + 1] = f_exp2(v);
    out[8 * i + 2] = f_floor(v);
    out[8 * i + 3] = f_rint(v);
    out[8 * i + 4] = f_fabs(v);
    out[8 * i + 5] = f_clamp(v, -1.0f, 1.0f);
    out[8 * i + 6] = f_fmax(v, 0.25f);
    out[8 * i + 7] = f_fmin(v, 0.25f);
}
__kernel void powers(__global const float *x, __global const float *s, __global float *out,
                     const int n)
{
    const int i = get_global_id(0);
    if (i < n)
        out[i] = spec_pow(x[i], s[i]);
}
__kernel void vectors(__global const float4 *a, __global const float4 *b, __global float4 *out,
                      const int n)
{
    const int i = get_global_id(0);
    if (i >= n)
        return;
    const float3 p = a[i].xyz, q = b[i].xyz;
    out[3 * i] = (float4)(dot3(p, q), length3(p), dot4(a[i], b[i]), length2(p.xy));
    out[3 * i + 1] = (float4)(cross3(p, q), f_smoothstep(-2.0f, 3.0f, p.x));
    out[3 * i + 2] = (float4)(normalize3(p), f_mix(p.x, q.x, 0.3f));
}
"""


@pytest.fixture(scope="module", params=[0, 1], ids=["inline", "library"])
def program(request, renderer, tmp_path_factory):
    path = tmp_path_factory.mktemp("inline_math") / "inline_math.cl"
    path.write_text(SRC)
    return programs.build(renderer.ctx, path, {"CLSHADE_LIBRARY_MATH": request.param})


def run(renderer, program, entry, outputs, *arrays):
    import pyopencl as cl

    mf = cl.mem_flags
    n = len(arrays[0])
    bufs = [cl.Buffer(renderer.ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=a) for a in arrays]
    out = np.zeros(outputs * n, np.float32)
    ob = cl.Buffer(renderer.ctx, mf.WRITE_ONLY, out.nbytes)
    k = cl.Kernel(program, entry)
    k(renderer.queue, (n,), None, *bufs, ob, np.int32(n))
    cl.enqueue_copy(renderer.queue, out, ob)
    return out


def test_exp2_log2_and_the_scalar_helpers(renderer, program):
    rng = np.random.default_rng(7)
    x = np.concatenate([np.float32(2.0) ** rng.uniform(-126, 30, 3000),   # log2's range
                        rng.uniform(-130, 128, 3000),                     # exp2's
                        rng.uniform(-4, 4, 2000), [0.5, 1.5, 2.5, -0.5, -2.5, 1.0, 0.0, -0.0],
                        [np.nan]]).astype(np.float32)
    got = run(renderer, program, "scalar", 8, x).reshape(-1, 8)
    x64 = x.astype(np.float64)
    pos = x > 0
    log_err = np.abs(got[pos, 0] - np.log2(x64[pos])) / np.maximum(np.abs(np.log2(x64[pos])), 1)
    assert log_err.max() < 5e-7
    ok = np.isfinite(x) & (x >= -126) & (x <= 127)
    want = np.exp2(x64[ok])
    assert (np.abs(got[ok, 1] - want) / want).max() < 5e-7
    assert (got[x < -126.5, 1] == 0).all() and np.isinf(got[np.isfinite(x) & (x > 127.5), 1]).all()
    f = np.isfinite(x)
    np.testing.assert_array_equal(got[f, 2], np.floor(x[f]))
    np.testing.assert_array_equal(got[f, 3], np.rint(x[f]))  # halves to even, as rint
    np.testing.assert_array_equal(got[:, 4], np.abs(x))
    np.testing.assert_array_equal(got[f, 5], np.clip(x[f], -1, 1))
    assert got[-1, 5] == -1.0  # clamp(NaN) = lo, as fmin(fmax(NaN, lo), hi)
    np.testing.assert_array_equal(got[:, 6], np.fmax(x, np.float32(0.25)))  # NaN: the number
    np.testing.assert_array_equal(got[:, 7], np.fmin(x, np.float32(0.25)))


def test_vector_helpers(renderer, program):
    rng = np.random.default_rng(8)
    a = rng.uniform(-10, 10, (4000, 4)).astype(np.float32)
    b = rng.uniform(-10, 10, (4000, 4)).astype(np.float32)
    got = run(renderer, program, "vectors", 12, a, b).reshape(-1, 3, 4)
    a64, b64 = a.astype(np.float64), b.astype(np.float64)
    p, q = a64[:, :3], b64[:, :3]
    tol = 1e-5 * (np.abs(p) * np.abs(q)).sum(1)
    assert (np.abs(got[:, 0, 0] - (p * q).sum(1)) <= tol).all()
    np.testing.assert_allclose(got[:, 0, 1], np.linalg.norm(p, axis=1), rtol=3e-7)
    assert (np.abs(got[:, 0, 2] - (a64 * b64).sum(1)) <= 1e-5 * np.abs(a64 * b64).sum(1)).all()
    np.testing.assert_allclose(got[:, 0, 3], np.linalg.norm(p[:, :2], axis=1), rtol=3e-7)
    np.testing.assert_allclose(got[:, 1, :3], np.cross(p, q), atol=1e-4)
    t = np.clip((p[:, 0] + 2.0) / 5.0, 0.0, 1.0)
    np.testing.assert_allclose(got[:, 1, 3], t * t * (3 - 2 * t), atol=1e-6)  # smoothstep
    assert got[:, 1, 3].min() == 0.0 and got[:, 1, 3].max() == 1.0  # flat beyond the edges
    np.testing.assert_allclose(got[:, 2, :3], p / np.linalg.norm(p, axis=1)[:, None], atol=3e-7)
    np.testing.assert_allclose(got[:, 2, 3], p[:, 0] + (q[:, 0] - p[:, 0]) * 0.3, atol=1e-5)


def test_specular_power(renderer, program):
    """lighting.h's spec_pow: whole exponents by squaring, others by exp2/log2, 0 where the
    base is not positive (and 0^0 = 1), against numpy's power in float64."""
    rng = np.random.default_rng(9)
    x = np.concatenate([rng.uniform(0, 1, 4000), rng.uniform(0.99, 1.0 + 1e-6, 1000),
                        [0.0, -0.5, 0.0, 1.0]]).astype(np.float32)
    s = np.concatenate([rng.integers(0, 256, 2500), rng.uniform(0, 300, 2500),
                        [20.0, 20.0, 0.0, 300.0]]).astype(np.float32)
    got = run(renderer, program, "powers", 1, x, s)
    want = np.where(x > 0, np.power(x.astype(np.float64), s), np.where(s == 0, 1.0, 0.0))
    assert np.abs(got - want).max() < 4e-6  # a thousandth of an 8-bit step
    big = want > 1e-30
    # relative: float rounding grown by up to 8 squarings, or by |s log2 x| in exp2
    rel = np.abs(got[big] - want[big]) / want[big]
    assert rel.max() < 2e-5 and np.median(rel) < 1e-6
    assert (np.abs(got[~big] - want[~big]) < 1e-30).all()
