"""The scene as plain data: render settings, camera, lights, materials, objects.

Nothing here touches OpenCL.  Every dataclass validates and normalises its fields when it is
made, raising SceneError naming the field, so a Scene that exists can be rendered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from .. import mathutil as mu
from .. import validate as v
from ..errors import SceneError
from ..shadows.filters import parse_filter, parse_map_size
from .animation import MAX_MOTION_SAMPLES, Exposure, Motion, parse_method
from .meshes import Mesh
from .textures import WRAP_MODES, Texture, load_texture, parse_texture_filter

SHADING_MODES = ("phong", "blinn", "gouraud", "flat", "ambient", "diffuse", "specular",
                 "shadow")
LIGHT_TYPES = ("directional", "point", "spot")
CULL_MODES = ("none", "back", "front")
MAX_SIZE = 16384  # pixels along either axis, samples included (the fixed-point range)
MAX_LIGHTS = 32
MAX_SUPERSAMPLE = 8


_FIELD_NAMES: dict = {}  # dataclass: its fields' names, in order


def _check(obj, checks: dict) -> None:
    """Run ``checks[name](value, name)`` for each field and store the normalised value."""
    names = _FIELD_NAMES.get(type(obj))
    if names is None:
        names = _FIELD_NAMES[type(obj)] = tuple(f.name for f in fields(obj))
    d = obj.__dict__
    for name in names:
        check = checks.get(name)
        if check is not None:
            object.__setattr__(obj, name, check(d[name], name))


def _shader_file(x, key):
    if x is None:
        return None
    if not isinstance(x, (str, Path)):
        raise SceneError(f"expected a path to an OpenCL C file, got {x!r}", key)
    path = Path(x)
    if not path.is_file():
        raise SceneError(f"no such shader file: {path}", key)
    return str(path.resolve())


#: RenderSettings's checks of each field (made once)
_RENDER_CHECKS = {
    "width": lambda x, k: v.integer(x, k, lo=1, hi=MAX_SIZE),
    "height": lambda x, k: v.integer(x, k, lo=1, hi=MAX_SIZE),
    "background": v.color,
    "shading": lambda x, k: v.choice(x, k, SHADING_MODES),
    "supersample": lambda x, k: v.integer(x, k, lo=1, hi=MAX_SUPERSAMPLE),
    "srgb": v.boolean,
    "cull": lambda x, k: v.choice(x, k, CULL_MODES),
    "shadow_filter": parse_filter,
    "shadow_map_size": parse_map_size,
    "shadow_radius": lambda x, k: v.number(x, k, lo=0.0, hi=64.0, lo_open=True),
    "time": v.number,
    "motion_blur": lambda x, k: v.integer(x, k, lo=0, hi=MAX_MOTION_SAMPLES),
    "shutter": lambda x, k: v.number(x, k, lo=0.0, hi=1.0),
    "fps": lambda x, k: v.number(x, k, lo=0.0, hi=100000.0, lo_open=True),
    "motion_blur_method": parse_method,
    "pixel_shader": _shader_file,
    "vertex_shader": _shader_file,
    "texture_filter": parse_texture_filter,
}


@dataclass(frozen=True)
class RenderSettings:
    """How to render: image size, background, shading mode, supersampling, output encoding.

    width, height   output size in pixels (1 .. 16384 including supersampling)
    background      linear RGB of pixels no surface covers
    shading         phong | blinn | gouraud | flat | ambient | diffuse | specular
    supersample     S: S x S samples per pixel, box-filtered (1 = off)
    srgb            encode the output with the sRGB transfer function (default: linear values)
    cull            none | back | front; faces are two-sided (lit on the side seen) when none
    shadow_filter   hard | pcf4 | pcf16 | pcf64 | pcf:K | bilinear | bilinear:K | disk:N |
                    pcss | pcss:N  (see clshade.shadows.filters.ShadowFilter)
    shadow_map_size default shadow-map resolution of every shadow-casting light: an
                    integer (square) or "WxH"; 4 .. 8192 per axis
    shadow_radius   radius of the disk filter, in shadow-map texels
    time            the scene time (seconds) the frame shows; its exposure ends there
    motion_blur     N: samples per pixel along the motion (image-space methods) or sub-frames
                    (reference); 0 = off
    shutter         the fraction of the frame interval the shutter is open, 0 .. 1: the
                    exposure is [time - shutter / fps, time]
    fps             frames per second (the frame interval is 1 / fps)
    motion_blur_method  auto (velocity where objects move, camera where only the camera
                    does) | velocity (per-pixel velocities, McGuire et al. 2012) | camera (the
                    thesis: depth reprojected with the camera's matrices; sees camera motion
                    only) | reference (the average of N rendered sub-frames)
    pixel_shader    a file of OpenCL C defining pixel_shader() (docs/shaders.md), which
                    replaces the lighting equation; a scene file's path is relative to it
    vertex_shader   a file defining vertex_shader(), run on every vertex before the
                    model-view transform (camera and shadow passes alike)
    texture_filter  nearest | bilinear | trilinear | anisotropic:N (N = 2, 4, 8, 16): how
                    textures are filtered (clshade.scene.textures, kernels/texture.h)
    """

    width: int = 640
    height: int = 360
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shading: str = "phong"
    supersample: int = 1
    srgb: bool = False
    cull: str = "none"
    shadow_filter: str = "pcf16"
    shadow_map_size: tuple[int, int] | int | str = 1024
    shadow_radius: float = 2.0
    time: float = 0.0
    motion_blur: int = 0
    shutter: float = 0.5
    fps: float = 30.0
    motion_blur_method: str = "auto"
    pixel_shader: str | None = None
    vertex_shader: str | None = None
    texture_filter: str = "trilinear"

    def __post_init__(self) -> None:
        _check(self, _RENDER_CHECKS)
        for name, n in (("width", self.width), ("height", self.height)):
            if n * self.supersample > MAX_SIZE:
                raise SceneError(f"{n} x supersample {self.supersample} exceeds the largest "
                                 f"sample grid, {MAX_SIZE}", name)

    @property
    def exposure(self) -> Exposure:
        return Exposure(self.time - self.shutter / self.fps, self.time)


@dataclass(frozen=True)
class Camera:
    """A perspective camera (gluLookAt + gluPerspective), positions in world units.

    fov is the vertical field of view in degrees; near and far bound the visible depth
    (0 < near < far).  motion moves position and target together (velocity) or along a
    keyframed path of positions and targets; a camera does not spin.
    """

    position: tuple[float, float, float] = (0.0, 2.0, 6.0)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov: float = 45.0
    near: float = 0.1
    far: float = 100.0
    motion: Motion | None = None

    def __post_init__(self) -> None:
        if self.motion is not None:
            m = _motion(self.motion, "motion")
            if any(m.spin):
                raise SceneError("a camera does not spin; give a path of targets instead",
                                 "motion.spin")
            try:
                m.check_keys(("position", "target"), "camera")
            except SceneError as exc:
                raise exc.within("motion") from None
            object.__setattr__(self, "motion", None if m.still else m)
        _check(self, {
            "position": v.vec, "target": v.vec, "up": v.unit_direction,
            "fov": lambda x, k: v.number(x, k, lo=0.0, hi=180.0, lo_open=True, hi_open=True),
            "near": lambda x, k: v.number(x, k, lo=0.0, lo_open=True),
            "far": lambda x, k: v.number(x, k, lo=0.0, lo_open=True),
        })
        if self.far <= self.near:
            raise SceneError(f"must be greater than near ({self.near:g}), got {self.far:g}",
                             "far")
        self._check_pose()

    def _check_pose(self) -> None:
        """That the camera looks somewhere, and not along its up vector (in Python floats: a
        frame checks three poses of a moving camera, and numpy costs more on 3-vectors)."""
        (px, py, pz), (tx, ty, tz), (ux, uy, uz) = self.position, self.target, self.up
        dx, dy, dz = tx - px, ty - py, tz - pz
        n = math.sqrt(dx * dx + dy * dy + dz * dz)
        if n < 1e-12 * max(1.0, abs(px), abs(py), abs(pz)):
            raise SceneError("target equals position: the camera looks nowhere", "target")
        dx, dy, dz = dx / n, dy / n, dz / n
        cx, cy, cz = dy * uz - dz * uy, dz * ux - dx * uz, dx * uy - dy * ux
        if math.sqrt(cx * cx + cy * cy + cz * cz) < 1e-6:
            raise SceneError("up is parallel to the view direction", "up")

    def view(self) -> np.ndarray:
        v = self.__dict__.get("_view")
        if v is None:  # a Camera never changes: its view matrix is computed once
            v = mu.look_at(self.position, self.target, self.up)
            v.setflags(write=False)
            object.__setattr__(self, "_view", v)
        return v

    def at(self, t: float) -> Camera:
        """This camera as it is at time t, still."""
        m = self.motion
        if m is None:
            return self
        pos = _moved(m.value("position", t, self.position), m.velocity, t)
        tgt = _moved(m.value("target", t, self.target), m.velocity, t)
        # the new pose is checked as a new Camera's would be; the other fields are this
        # one's, checked already (a frame asks for three poses of a moving camera)
        moved = object.__new__(Camera)
        moved.__dict__.update({k: self.__dict__[k] for k in _CAMERA_FIELDS})
        moved.__dict__.update(position=_finite3(pos, "position"),
                              target=_finite3(tgt, "target"), motion=None)
        moved._check_pose()
        return moved

    def projection(self, aspect: float) -> np.ndarray:
        return mu.perspective(self.fov, aspect, self.near, self.far)


@dataclass(frozen=True)
class Light:
    """A light (OpenGL's model): directional, point or spot.

    position      world position (point, spot)
    direction     the way the light travels (directional) or the spot's axis; normalised
    ambient, diffuse, specular   RGB intensities (l_a, l_d, l_s)
    attenuation   (k_c, k_l, k_q): att = 1/(k_c + k_l d + k_q d^2) for point and spot
    inner_cone, outer_cone       spot half-angles in degrees; full intensity inside inner,
                                 none outside outer, linear in the cosine between
    shadows         cast shadows (shadow mapping); off by default
    shadow_map_size this light's shadow-map resolution (default: the render setting)
    shadow_bias     constant depth bias, in shadow-map texels (scale-free)
    shadow_slope_bias   depth bias per unit of tan(angle between normal and light), texels
    shadow_normal_offset  receiver offset along its normal before the lookup, in texels
    light_size      for PCSS soft shadows: the light's diameter in world units (point, spot)
                    or its angular diameter in degrees (directional; the sun is about 0.53)
    """

    type: str = "point"
    position: tuple[float, float, float] = (0.0, 4.0, 0.0)
    direction: tuple[float, float, float] = (0.0, -1.0, 0.0)
    ambient: tuple[float, float, float] = (0.0, 0.0, 0.0)
    diffuse: tuple[float, float, float] = (1.0, 1.0, 1.0)
    specular: tuple[float, float, float] = (1.0, 1.0, 1.0)
    attenuation: tuple[float, float, float] = (1.0, 0.0, 0.0)
    inner_cone: float = 20.0
    outer_cone: float = 30.0
    shadows: bool = False
    shadow_map_size: tuple[int, int] | int | str | None = None
    shadow_bias: float = 0.6
    shadow_slope_bias: float = 1.0
    shadow_normal_offset: float = 1.0
    light_size: float = 0.2

    def __post_init__(self) -> None:

        _check(self, {
            "type": lambda x, k: v.choice(x, k, LIGHT_TYPES),
            "position": v.vec, "direction": v.unit_direction,
            "ambient": v.color, "diffuse": v.color, "specular": v.color,
            "attenuation": lambda x, k: v.vec(x, k, lo=0.0),
            "inner_cone": lambda x, k: v.number(x, k, lo=0.0, hi=90.0),
            "outer_cone": lambda x, k: v.number(x, k, lo=0.0, hi=90.0),
            "shadows": v.boolean,
            "shadow_map_size": lambda x, k: None if x is None else parse_map_size(x, k),
            "shadow_bias": lambda x, k: v.number(x, k, lo=0.0, hi=100.0),
            "shadow_slope_bias": lambda x, k: v.number(x, k, lo=0.0, hi=100.0),
            "shadow_normal_offset": lambda x, k: v.number(x, k, lo=0.0, hi=100.0),
            "light_size": lambda x, k: v.number(x, k, lo=0.0, hi=1e6),
        })
        if self.type == "directional" and self.light_size > 20.0:
            raise SceneError(f"a directional light's size is an angle in degrees, at most 20, "
                             f"got {self.light_size:g}", "light_size")
        if sum(self.attenuation) <= 0.0:
            raise SceneError("at least one coefficient must be positive (1/0 is not a light)",
                             "attenuation")
        if self.inner_cone > self.outer_cone:
            raise SceneError(f"inner_cone ({self.inner_cone:g}) is wider than outer_cone "
                             f"({self.outer_cone:g})", "inner_cone")


def _texture(srgb: bool):
    def check(x, key):
        if x is None or isinstance(x, Texture):
            return x
        if not isinstance(x, (str, Path)):
            raise SceneError(f"expected a path to an image file, got {x!r}", key)
        return load_texture(x, srgb, key)
    return check


def _cutoff(x, key):
    return None if x is None else v.number(x, key, lo=0.0, hi=1.0, lo_open=True)


#: the Material keys that only mean something with a texture
TEXTURE_KEYS = ("texture_wrap", "uv_scale", "uv_offset", "alpha_cutoff")


@dataclass(frozen=True)
class Material:
    """OpenGL's material: m_a, m_d, m_s, m_e (RGB) and the Phong exponent s (shininess);
    and its texture maps (clshade.scene.textures; docs/assets.md).

    texture            base-colour map (sRGB): its texel multiplies ambient and diffuse
                       (GL_MODULATE); a path or a Texture
    specular_texture   a map (linear) whose texel multiplies the specular colour
    emission_texture   a map (sRGB) whose texel multiplies the emission colour
    texture_wrap       repeat | clamp | mirror, outside [0, 1]
    uv_scale, uv_offset  the texture coordinates used are uv * uv_scale + uv_offset
    alpha_cutoff       alpha mask: where the base map's alpha (bilinear, level 0) is below
                       it, the surface is cut out, in the view and in shadow maps (None:
                       alpha is not used)
    """

    ambient: tuple[float, float, float] = (0.2, 0.2, 0.2)
    diffuse: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: tuple[float, float, float] = (1.0, 1.0, 1.0)
    emission: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shininess: float = 32.0
    texture: Texture | str | None = None
    specular_texture: Texture | str | None = None
    emission_texture: Texture | str | None = None
    texture_wrap: str = "repeat"
    uv_scale: tuple[float, float] = (1.0, 1.0)
    uv_offset: tuple[float, float] = (0.0, 0.0)
    alpha_cutoff: float | None = None

    def __post_init__(self) -> None:
        _check(self, {
            "ambient": v.color, "diffuse": v.color, "specular": v.color, "emission": v.color,
            "shininess": lambda x, k: v.number(x, k, lo=0.0, hi=10000.0),
            "texture": _texture(True), "specular_texture": _texture(False),
            "emission_texture": _texture(True),
            "texture_wrap": lambda x, k: v.choice(x, k, WRAP_MODES),
            "uv_scale": lambda x, k: v.vec(x, k, 2), "uv_offset": lambda x, k: v.vec(x, k, 2),
            "alpha_cutoff": _cutoff,
        })
        if not self.textured:
            default = Material.__dataclass_fields__
            for k in TEXTURE_KEYS:
                if getattr(self, k) != default[k].default:
                    raise SceneError("applies only to a textured material (give texture, "
                                     "specular_texture or emission_texture)", k)
        if self.alpha_cutoff is not None and self.texture is None:
            raise SceneError("an alpha mask needs a base-colour texture (texture = ...) "
                             "whose alpha it tests", "alpha_cutoff")

    @property
    def maps(self) -> tuple:
        """(base colour, specular, emission) textures, None where absent."""
        return (self.texture, self.specular_texture, self.emission_texture)

    @property
    def textured(self) -> bool:
        return any(t is not None for t in self.maps)


def _scale3(x, key: str) -> tuple[float, float, float]:
    s = (v.number(x, key),) * 3 if not isinstance(x, (list, tuple, np.ndarray)) else v.vec(x, key)
    if any(c == 0.0 for c in s):
        raise SceneError(f"scale must not be zero, got {x!r}", key)
    return s  # type: ignore[return-value]


@dataclass(frozen=True)
class Object:
    """A mesh placed in the world: scale, then rotate (X, Y, Z degrees), then translate.

    cast_shadows, receive_shadows   take part in shadow mapping (both on by default)
    motion          velocity, spin and/or a keyframed path of translate and rotate (see
                    clshade.motion); translate and rotate are the pose at t = 0
    """

    mesh: Mesh
    material: Material = field(default_factory=Material)
    translate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    scale: tuple[float, float, float] | float = 1.0
    name: str = ""
    cast_shadows: bool = True
    receive_shadows: bool = True
    motion: Motion | None = None

    def __post_init__(self) -> None:
        if self.motion is not None:
            m = _motion(self.motion, "motion")
            try:
                m.check_keys(("translate", "rotate"), "object")
            except SceneError as exc:
                raise exc.within("motion") from None
            object.__setattr__(self, "motion", None if m.still else m)
        if not isinstance(self.mesh, Mesh):
            raise SceneError(f"expected a Mesh, got {type(self.mesh).__name__}", "mesh")
        if not isinstance(self.material, Material):
            raise SceneError(f"expected a Material, got {type(self.material).__name__}",
                             "material")
        _check(self, {"translate": v.vec, "rotate": v.vec, "scale": _scale3,
                      "cast_shadows": v.boolean, "receive_shadows": v.boolean})
        if self.material.textured and self.mesh.uvs is None:
            key = next(k for k, t in zip(("texture", "specular_texture", "emission_texture"),
                                         self.material.maps, strict=True) if t is not None)
            raise SceneError(f"a texture needs texture coordinates, and mesh "
                             f"{self.mesh.name or '(unnamed)'!r} has none (no UVs)",
                             f"material.{key}")

    @property
    def mirrored(self) -> bool:
        """Whether the transform mirrors (an odd number of negative scale factors: its
        determinant is negative), so the mesh's triangles wind the other way in the world."""
        s = self.scale
        return (s[0] * s[1] * s[2] if isinstance(s, tuple) else s) < 0

    def world_bounds(self) -> np.ndarray:
        """(2, 3) world-space axis-aligned bounds [min, max] (zeros for an empty mesh)."""
        cached = self.__dict__.get("_world_bounds")
        if cached is not None:
            return cached
        if len(self.mesh.positions) == 0:
            b = np.zeros((2, 3))
        else:
            corners = self.mesh.__dict__.get("_box_corners")
            if corners is None:  # (a Mesh never changes: its box's corners are kept)
                lo, hi = self.mesh.bounds
                corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0])
                                    for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
                corners.setflags(write=False)
                object.__setattr__(self.mesh, "_box_corners", corners)
            w = (self.model_matrix() @ corners.T)[:3].tolist()  # (rows x, y, z of 8 corners)
            b = np.array([[min(r) for r in w], [max(r) for r in w]])
        b.setflags(write=False)
        object.__setattr__(self, "_world_bounds", b)  # an Object never changes: keep it
        return b

    def model_matrix(self) -> np.ndarray:
        m = self.__dict__.get("_model_matrix")
        if m is None:
            # translate @ rotate_xyz @ scale, composed directly (the same values: each entry
            # of those products is one term plus zeros)
            # (in Python floats from the rotation's rows: the same products, without numpy's
            # cost on a 4 x 4)
            r = (mu.rotate_xyz(self.rotate)[:3, :3].tolist() if any(self.rotate)
                 else ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)))
            s = self.scale if isinstance(self.scale, tuple) else (self.scale,) * 3
            m = np.array([[row[0] * s[0], row[1] * s[1], row[2] * s[2], t]
                          for row, t in zip(r, self.translate, strict=True)]
                         + [[0.0, 0.0, 0.0, 1.0]])
            m.setflags(write=False)
            object.__setattr__(self, "_model_matrix", m)
        return m

    def at(self, t: float) -> Object:
        """This object as it is at time t, still."""
        m = self.motion
        if m is None:
            return self
        tr = _moved(m.value("translate", t, self.translate), m.velocity, t)
        rot = _moved(m.value("rotate", t, self.rotate), m.spin, t)
        # the new placement is checked as a new Object's would be; the other fields are this
        # one's, checked already (a frame asks for three placements of every moving object)
        moved = object.__new__(Object)
        moved.__dict__.update({k: self.__dict__[k] for k in _OBJECT_FIELDS})
        moved.__dict__.update(translate=_finite3(tr, "translate"),
                              rotate=_finite3(rot, "rotate"), motion=None)
        return moved


def _moved(value, rate, t: float) -> tuple:
    """value + rate * t, each component (numpy's float64 arithmetic, in Python floats)."""
    t = float(t)
    (a0, a1, a2), (r0, r1, r2) = value, rate
    return (float(a0) + float(r0) * t, float(a1) + float(r1) * t, float(a2) + float(r2) * t)


def _finite3(x: tuple, key: str) -> tuple:
    """A pose's 3-vector of Python floats as v.vec would give it (its error where one is not
    finite: a motion over a long time can overflow)."""
    if math.isfinite(x[0]) and math.isfinite(x[1]) and math.isfinite(x[2]):
        return x
    return v.vec(x, key)


def _motion(m, key: str) -> Motion:
    if isinstance(m, dict):
        names = [f.name for f in fields(Motion)]
        for k in m:
            if k not in names:
                raise SceneError(f"unknown key (expected {', '.join(names)})", f"{key}.{k}")
        if not isinstance(m.get("path", []), (list, tuple)):
            raise SceneError("expected an array of keyframe tables", f"{key}.path")
        try:
            return Motion(**m)
        except SceneError as exc:
            raise exc.within(key) from None
    if not isinstance(m, Motion):
        raise SceneError(f"expected a Motion, got {type(m).__name__}", key)
    return m


_OBJECT_FIELDS = tuple(f.name for f in fields(Object))


@dataclass(frozen=True)
class Scene:
    """Everything one frame needs.  ``path`` is the file it came from, if any; ``notes``,
    one line per mesh file, what its files hold that clshade does not use."""

    render: RenderSettings = field(default_factory=RenderSettings)
    camera: Camera = field(default_factory=Camera)
    ambient: tuple[float, float, float] = (0.2, 0.2, 0.2)
    lights: tuple[Light, ...] = ()
    objects: tuple[Object, ...] = ()
    path: Path | None = None
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "lights", tuple(self.lights))
        object.__setattr__(self, "objects", tuple(self.objects))
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes))
        _check(self, {"ambient": v.color})
        if len(self.lights) > MAX_LIGHTS:
            raise SceneError(f"at most {MAX_LIGHTS} lights, got {len(self.lights)}", "lights")
        for i, light in enumerate(self.lights):
            if not isinstance(light, Light):
                raise SceneError(f"expected a Light, got {type(light).__name__}", f"lights[{i}]")
        for i, o in enumerate(self.objects):
            if not isinstance(o, Object):
                raise SceneError(f"expected an Object, got {type(o).__name__}", f"objects[{i}]")

    @property
    def animated(self) -> bool:
        """Whether the camera or any object has motion."""
        return self.camera.motion is not None or any(o.motion is not None for o in self.objects)

    def at(self, t: float) -> Scene:
        """The scene as it is at time t: every object and the camera placed, and still."""
        if not self.animated:
            return self
        try:
            camera = self.camera.at(t)
        except SceneError as exc:
            raise SceneError(f"at t = {t:g}: {exc.message}", f"camera.{exc.key}") from None
        # the lights, settings and ambient are this scene's, checked already
        placed = object.__new__(Scene)
        placed.__dict__.update({k: self.__dict__[k] for k in _SCENE_FIELDS})
        placed.__dict__.update(camera=camera, objects=tuple(o.at(t) for o in self.objects))
        return placed


_SCENE_FIELDS = tuple(f.name for f in fields(Scene))
_CAMERA_FIELDS = tuple(f.name for f in fields(Camera))
