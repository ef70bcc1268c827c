"""The kernel ABI: numpy dtypes agree with the OpenCL compiler; build errors name file:line."""

from pathlib import Path

import numpy as np
import pyopencl as cl
import pytest

from clshade.gpu import structs
from clshade.errors import KernelBuildError
from clshade.gpu.programs import build

PROBE = r"""
#include "clshade.h"
#include "texture.h"
#define OFF(T, m) ((uint)(size_t)&(((T *)0)->m))
__kernel void probe(__global uint *out)
{
    uint i = 0;
    out[i++] = sizeof(Light);
    out[i++] = OFF(Light, position); out[i++] = OFF(Light, direction);
    out[i++] = OFF(Light, ambient); out[i++] = OFF(Light, diffuse);
    out[i++] = OFF(Light, specular); out[i++] = OFF(Light, attenuation);
    out[i++] = OFF(Light, spot); out[i++] = OFF(Light, shadow); out[i++] = OFF(Light, kind);
    out[i++] = sizeof(Material);
    out[i++] = OFF(Material, ambient); out[i++] = OFF(Material, diffuse);
    out[i++] = OFF(Material, specular); out[i++] = OFF(Material, emission);
    out[i++] = OFF(Material, params);
    out[i++] = sizeof(ObjectXform);
    out[i++] = OFF(ObjectXform, modelview); out[i++] = OFF(ObjectXform, normal);
    out[i++] = sizeof(ObjectMotion);
    out[i++] = OFF(ObjectMotion, clip_start); out[i++] = OFF(ObjectMotion, clip_end);
    out[i++] = sizeof(ShadowFace);
    out[i++] = OFF(ShadowFace, eye_to_clip); out[i++] = OFF(ShadowFace, map);
    out[i++] = OFF(ShadowFace, range); out[i++] = OFF(ShadowFace, plane_to_clip);
    out[i++] = sizeof(TriSetup);
    out[i++] = OFF(TriSetup, xy01); out[i++] = OFF(TriSetup, xy2f);
    out[i++] = OFF(TriSetup, bbox); out[i++] = OFF(TriSetup, depth);
    out[i++] = OFF(TriSetup, invw); out[i++] = OFF(TriSetup, bary0);
    out[i++] = OFF(TriSetup, bary1); out[i++] = OFF(TriSetup, bary2);
    out[i++] = sizeof(ObjectMaps);
    out[i++] = OFF(ObjectMaps, maps); out[i++] = OFF(ObjectMaps, sampler);
    out[i++] = OFF(ObjectMaps, uv); out[i++] = OFF(ObjectMaps, alpha);
    out[i++] = CLSHADE_ABI_VERSION;
}
"""


def expected():
    out = []
    for dt in (structs.LIGHT, structs.MATERIAL, structs.OBJECT_XFORM, structs.OBJECT_MOTION,
               structs.SHADOW_FACE, structs.TRI_SETUP, structs.OBJECT_MAPS):
        out.append(dt.itemsize)
        out += [dt.fields[name][1] for name in dt.names]
    return out + [structs.ABI_VERSION]


def test_struct_layouts_match_the_device(renderer, tmp_path):
    src = tmp_path / "probe.cl"
    src.write_text(PROBE)
    prg = build(renderer.ctx, src)
    want = expected()
    buf = cl.Buffer(renderer.ctx, cl.mem_flags.WRITE_ONLY, 4 * len(want))
    prg.probe(renderer.queue, (1,), None, buf)
    got = np.empty(len(want), np.uint32)
    cl.enqueue_copy(renderer.queue, got, buf)
    assert got.tolist() == want


def test_build_error_names_the_kernel_file_and_line(renderer, tmp_path):
    src = tmp_path / "broken.cl"
    src.write_text('#include "clshade.h"\n__kernel void k(__global float *a)\n{\n'
                   "    a[0] = undefined_thing;\n}\n")
    with pytest.raises(KernelBuildError) as e:
        build(renderer.ctx, src)
    assert f"{src}:4:" in str(e.value)
    assert "undefined_thing" in str(e.value)


def test_error_in_an_included_header_names_the_header(renderer, tmp_path):
    (tmp_path / "bad.h").write_text("// a header\nint oops = ;\n")
    src = tmp_path / "uses.cl"
    src.write_text('#include "bad.h"\n__kernel void k(__global float *a) { a[0] = 1.0f; }\n')
    with pytest.raises(KernelBuildError, match=r"bad\.h:2:"):
        build(renderer.ctx, src)


def test_errors_map_back_where_the_compiler_ignores_line_directives():
    """NVIDIA's compiler reports '<kernel>:LINE' of the assembled source; the map built while
    inlining includes names the real file and line."""
    from clshade.gpu.programs import first_error, assemble_mapped

    src, origin = assemble_mapped("motion.cl")
    k = next(i for i, ln in enumerate(src.split("\n"), 1) if "inline float3 sample_color" in ln)
    msg = first_error(f"<kernel>:{k}:10: error: use of undeclared identifier 'x'", origin)
    want = next(n for n, ln in enumerate(
        (Path(__file__).parent.parent / "kernels" / "motion.cl").read_text().splitlines(), 1)
        if "inline float3 sample_color" in ln)
    assert msg.endswith(f"motion.cl:{want}: error: use of undeclared identifier 'x'"), msg
