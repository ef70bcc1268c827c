"""Scenes as data: camera, lights, materials, objects and their motion, meshes, and the TOML
loader.  Nothing here touches a device (no pyopencl)."""

from .animation import Exposure, Keyframe, Motion
from .files import load_mesh, load_mesh_groups
from .loader import load_scene, scene_from_dict
from .meshes import Mesh, cube, cylinder, plane, primitive, sphere, torus
from .model import Camera, Light, Material, Object, RenderSettings, Scene
from .textures import Texture, load_texture

__all__ = ["Camera", "Exposure", "Keyframe", "Light", "Material", "Mesh", "Motion", "Object",
           "RenderSettings", "Scene", "Texture", "cube", "cylinder", "load_mesh",
           "load_mesh_groups", "load_scene", "plane",
           "load_texture", "primitive", "scene_from_dict", "sphere", "torus"]
