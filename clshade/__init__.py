"""clshade: a renderer written as OpenCL kernels, orchestrated from Python.

    import clshade
    scene = clshade.load_scene("scenes/demo.toml")
    image = clshade.Renderer().render(scene)          # (H, W, 3) uint8
"""

from .errors import ClshadeError, DeviceError, KernelBuildError, SceneError
from .renderer import Frame, GBuffer, PendingFrame, Renderer
from .scene import (
    Camera,
    Keyframe,
    Light,
    Material,
    Mesh,
    Motion,
    Object,
    RenderSettings,
    Scene,
    Texture,
    cube,
    cylinder,
    load_mesh,
    load_mesh_groups,
    load_scene,
    load_texture,
    plane,
    primitive,
    scene_from_dict,
    sphere,
    torus,
)
from .version import __version__

__all__ = [
    "__version__",
    "Camera", "ClshadeError", "DeviceError", "Frame", "GBuffer", "KernelBuildError", "Keyframe",
    "Light", "Material", "Motion", "Mesh", "Object", "PendingFrame", "RenderSettings",
    "Renderer", "Scene", "Texture",
    "SceneError", "cube", "cylinder", "load_mesh", "load_mesh_groups", "load_scene", "load_texture",
    "plane", "primitive",
    "scene_from_dict", "sphere", "torus",
]
