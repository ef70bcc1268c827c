"""A peer for the benchmarks: pyrender (OpenGL; on a CPU, Mesa's llvmpipe) rendering the same
scene as clshade, in its own virtual environment (bench/peers/README.md).

    python pyrender_peer.py SCENE.toml WIDTH HEIGHT [--shadows all|spot|none]

Builds the scene from clshade's scene loader (pure Python: the same meshes, camera, lights
and resolution), renders one frame to check, prints 'ready', then renders one frame (read back
to numpy) for each line on stdin, answering 'ok' after each.  pyrender shades with its own
PBR model, so the pictures differ; the work per frame is what is compared.
"""

import os
import sys

import numpy as np

np.infty = np.inf  # pyrender on numpy 2
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")  # Mesa: llvmpipe on a CPU, surfaceless
os.environ.setdefault("EGL_PLATFORM", "surfaceless")

try:  # no display: pyglet must not look for one (pyrender imports it for its viewer)
    import pyglet

    pyglet.options["headless"] = True
except ImportError:
    pass

import pyrender  # noqa: E402
import trimesh  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
from clshade.mathutil import look_at  # noqa: E402  (numpy only)
from clshade.scene import load_scene  # noqa: E402  (numpy + trimesh only, no OpenCL)


def pose(eye, target, up):
    """Camera-to-world: the inverse of clshade's look_at (the view matrix)."""
    return np.linalg.inv(look_at(eye, target, up))


def light_pose(position, direction):
    d = np.asarray(direction, float)
    d /= np.linalg.norm(d)
    up = (0, 0, 1) if abs(d[1]) > 0.9 else (0, 1, 0)
    return pose(position, np.asarray(position) + d, up)


def build(path, width, height, shadows):
    sc = load_scene(path)
    scene = pyrender.Scene(ambient_light=np.asarray(sc.ambient), bg_color=(0, 0, 0, 1))
    for o in sc.objects:
        m = o.mesh
        tm = trimesh.Trimesh(m.positions, m.faces, vertex_normals=m.normals, process=False)
        mat = pyrender.MetallicRoughnessMaterial(baseColorFactor=(*o.material.diffuse, 1.0),
                                                 metallicFactor=0.0, roughnessFactor=0.6)
        scene.add(pyrender.Mesh.from_trimesh(tm, material=mat, smooth=True),
                  pose=o.model_matrix())
    cam = sc.camera
    scene.add(pyrender.PerspectiveCamera(yfov=np.radians(cam.fov), aspectRatio=width / height,
                                         znear=cam.near, zfar=cam.far),
              pose=pose(cam.position, cam.target, cam.up))
    flags = pyrender.RenderFlags.NONE
    for lt in sc.lights:
        colour = np.asarray(lt.diffuse)
        if lt.type == "spot":
            scene.add(pyrender.SpotLight(color=colour, intensity=20.0,
                                         innerConeAngle=np.radians(lt.inner_cone),
                                         outerConeAngle=np.radians(lt.outer_cone)),
                      pose=light_pose(lt.position, lt.direction))
            if shadows in ("all", "spot") and lt.shadows:
                flags |= pyrender.RenderFlags.SHADOWS_SPOT
        elif lt.type == "directional":
            scene.add(pyrender.DirectionalLight(color=colour, intensity=3.0),
                      pose=light_pose((0, 0, 0), lt.direction))
            if shadows == "all" and lt.shadows:
                flags |= pyrender.RenderFlags.SHADOWS_DIRECTIONAL
        else:
            scene.add(pyrender.PointLight(color=colour, intensity=20.0),
                      pose=light_pose(lt.position, (0, -1, 0)))
            if shadows == "all" and lt.shadows:
                flags |= pyrender.RenderFlags.SHADOWS_POINT
    return scene, flags


def main():
    path, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    shadows = sys.argv[sys.argv.index("--shadows") + 1] if "--shadows" in sys.argv else "none"
    scene, flags = build(path, width, height, shadows)
    r = pyrender.OffscreenRenderer(width, height)
    color, _ = r.render(scene, flags=flags)
    assert color.shape == (height, width, 3) and color.any()
    import OpenGL.GL as gl

    renderer_name = gl.glGetString(gl.GL_RENDERER).decode()
    print(f"ready {renderer_name}", flush=True)
    for line in sys.stdin:
        if line.strip() == "quit":
            break
        color, _ = r.render(scene, flags=flags)
        print("ok", flush=True)
    r.delete()


if __name__ == "__main__":
    main()
