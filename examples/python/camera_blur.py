"""clshade's motion-blur kernel in your own pyopencl program.

Renders a frame of scenes/motion.toml with clshade to get a colour buffer and its depth (any
renderer's would do: the kernel needs the lit colours, a depth buffer with reversed Z and an
object mask), then builds kernels/motion.cl into a context of its own and runs camera_blur on
plain numpy arrays.  Writes camera_blur.png; prints whether the result equals clshade's own
camera-blurred frame bit for bit.

    python examples/python/camera_blur.py [OUT.png]
"""

import sys
from pathlib import Path

import numpy as np
import pyopencl as cl
from PIL import Image

import clshade
import clshade.kernels as K
from clshade.kernels import blur_tile

ROOT = Path(__file__).resolve().parents[2]
W, H, SAMPLES = 320, 180, 16

# ---- inputs: a lit frame at the middle of the exposure, and its G-buffer
scene = clshade.load_scene(ROOT / "scenes" / "motion.toml")
r = clshade.Renderer()
settings = dict(width=W, height=H, supersample=1, srgb=False, shadow_map_size=512)
ex = r.settings(scene, **settings).exposure
mid = scene.at(ex.mid)
g = r.gbuffer(mid, **settings, motion_blur=0)
colour = np.zeros((H, W, 4), np.float32)
colour[..., :3] = g.color
depth = np.ascontiguousarray(g.depth, np.float32)
objects = np.ascontiguousarray(g.object, np.int32)

# ---- your own context, queue and buffers
ctx = cl.Context([r.device])  # any OpenCL device; this one is clshade's default, PoCL's CPU
queue = cl.CommandQueue(ctx)
mf = cl.mem_flags


def buf(a):
    return cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=np.ascontiguousarray(a))


reproject = K.reprojection(mid.camera, scene.at(ex.start).camera, scene.at(ex.end).camera,
                           W / H)  # Mat4[2]: the frame's clip space to the exposure's ends
out = cl.Buffer(ctx, mf.WRITE_ONLY, W * H * 16)
blur = cl.Kernel(K.build(ctx, "motion.cl"), "camera_blur")
background = np.zeros(4, np.float32)
background[:3] = scene.render.background
blur(queue, (W * H,), None, buf(colour), buf(objects), buf(depth),
     background.view(cl.cltypes.float4)[0], buf(reproject), np.int32(W), np.int32(H),
     np.int32(SAMPLES), np.float32(2 * blur_tile(W, H)), out)  # the longest blur, in samples
result = np.empty((H, W, 4), np.float32)
cl.enqueue_copy(queue, result, out)
mine = np.clip(result[..., :3], 0.0, 1.0)

# ---- clshade's own frame with the same method
theirs = r.render_float(scene, **settings, motion_blur=SAMPLES, motion_blur_method="camera")
same = np.array_equal(mine, theirs)
Image.fromarray((mine * 255 + 0.5).astype(np.uint8)).save(
    sys.argv[1] if len(sys.argv) > 1 else "camera_blur.png")
print(f"camera_blur on {r.device_entry.label}: bit for bit equal to clshade's frame: {same}")
sys.exit(0 if same else 1)
