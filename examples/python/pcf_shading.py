"""clshade's shading kernel, with shadow-map PCF, in your own pyopencl program.

Takes a frame's G-buffer and its light's shadow map from clshade (any renderer's would do,
in the layouts of docs/kernels.md), packs the lights, materials and shadow faces with
clshade.kernels' helpers, builds kernels/shade.cl with 8x8 PCF into a context of its own and
runs shade_pixels on plain numpy arrays.  Writes pcf_shading.png; prints whether the result
equals clshade's own lit samples bit for bit.

    python examples/python/pcf_shading.py [OUT.png]
"""

import sys
from pathlib import Path

import numpy as np
import pyopencl as cl
from PIL import Image

import clshade
import clshade.kernels as K

ROOT = Path(__file__).resolve().parents[2]
W, H = 320, 180

scene = clshade.load_scene(ROOT / "scenes" / "shadows.toml")
r = clshade.Renderer()
settings = dict(width=W, height=H, supersample=1, srgb=False, shadow_filter="pcf:8")
g = r.gbuffer(scene, **settings)          # normal, position, object; and clshade's colours
maps = r.shadow_maps(scene, **settings)   # each light's faces and depth

# ---- pack what shade_pixels reads
view = scene.camera.view()
lights, faces, atlas = K.pack_shadows(scene, maps, view)
materials = K.pack_materials([o.material for o in scene.objects])
for i, o in enumerate(scene.objects):
    materials[i]["params"][1] = 1.0 if o.receive_shadows else 0.0
n = W * H
normal = np.zeros((n, 4), np.float32)
normal[:, :3] = g.normal.reshape(n, 3)
position = np.zeros((n, 4), np.float32)
position[:, :3] = g.position.reshape(n, 3)
position[:, 3] = 1.0
objects = g.object.reshape(n).astype(np.int32)

# ---- your own context; the kernel specialised as clshade specialises it for this scene
ctx = cl.Context([r.device])
queue = cl.CommandQueue(ctx)
mf = cl.mem_flags


def buf(a):
    return cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=np.ascontiguousarray(a))


defines = K.lighting_defines(scene, "phong", r.settings(scene, **settings))
shade = cl.Kernel(K.build(ctx, "shade.cl", defines), "shade_pixels")
out = cl.Buffer(ctx, mf.READ_WRITE, n * 16)
cl.enqueue_fill_buffer(queue, out, np.float32(0.0), 0, n * 16)
ambient = np.zeros(4, np.float32)
ambient[:3] = scene.ambient
shade(queue, (n,), None, buf(normal), buf(position), buf(objects), buf(materials), buf(lights),
      ambient.view(cl.cltypes.float4)[0], buf(faces), buf(atlas), np.int32(W), out)
result = np.empty((n, 4), np.float32)
cl.enqueue_copy(queue, result, out)
mine = result[:, :3].reshape(H, W, 3)

hit = g.object >= 0
same = np.array_equal(mine[hit], g.color[hit])
Image.fromarray((np.clip(mine, 0, 1) * 255 + 0.5).astype(np.uint8)).save(
    sys.argv[1] if len(sys.argv) > 1 else "pcf_shading.png")
print(f"shade_pixels with {defines.get('SHADOW_FILTER')}/{defines.get('SHADOW_TAPS')} taps on "
      f"{r.device_entry.label}: bit for bit equal to clshade's samples: {same}")
sys.exit(0 if same else 1)
