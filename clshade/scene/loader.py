"""Loading scenes from TOML files (the format is documented in docs/scene-format.md)."""

from __future__ import annotations

import tomllib
from dataclasses import fields
from pathlib import Path

from ..errors import SceneError
from ..paths import scene_dir
from .files import DEFAULT_SMOOTH_ANGLE, load_mesh_groups, unused_in_file
from .meshes import PRIMITIVES, primitive
from .model import Camera, Light, Material, Object, RenderSettings, Scene

TOP_LEVEL = ("render", "camera", "ambient", "lights", "objects")
OBJECT_KEYS = ("mesh", "material", "translate", "rotate", "scale", "name", "cast_shadows",
               "receive_shadows", "motion")
#: material keys naming image files
MAP_KEYS = ("texture", "specular_texture", "emission_texture")
#: object keys the loader uses itself (not Object fields)
LOADER_KEYS = ("smooth_angle",)


def _table(value, key: str) -> dict:
    if not isinstance(value, dict):
        raise SceneError(f"expected a table, got {type(value).__name__}", key)
    return value


def _build(cls, table: dict, key: str, allowed: tuple[str, ...] | None = None):
    """cls(**table) with unknown keys refused and errors prefixed by ``key``."""
    names = allowed or tuple(f.name for f in fields(cls))
    for k in table:
        if k not in names:
            raise SceneError(f"unknown key (expected {', '.join(names)})", f"{key}.{k}")
    try:
        return cls(**table)
    except SceneError as exc:
        raise exc.within(key) from None


def _mesh(value, key: str, base: Path, cache: dict, smooth_angle=None) -> list:
    """The meshes an object's ``mesh`` names, each with its file's material fields (None
    for a primitive or a file without materials): one, or one per material of a file."""
    if isinstance(value, str):
        spec = {"type": value} if value in PRIMITIVES else {"file": value}
    else:
        spec = dict(_table(value, key))
    if ("type" in spec) == ("file" in spec):
        raise SceneError("give a primitive name (type = ...) or a mesh file (file = ...)", key)
    try:
        if "file" in spec:
            f = spec.pop("file")
            if not isinstance(f, str):
                raise SceneError(f"expected a path string, got {f!r}", "file")
            angle = spec.pop("smooth_angle", smooth_angle)
            if spec:
                raise SceneError("a mesh file takes only smooth_angle", next(iter(spec)))
            angle = DEFAULT_SMOOTH_ANGLE if angle is None else angle
            path = (base / f).resolve()
            if (path, angle) not in cache:
                try:
                    cache[(path, angle)] = load_mesh_groups(path, angle)
                    unused = unused_in_file(path)
                    if unused and path not in cache:
                        cache[path] = f"{path.name}: not used: {', '.join(unused)}"
                except SceneError as exc:
                    if exc.key == "smooth_angle":
                        raise
                    raise SceneError(exc.message) from None
            return cache[(path, angle)]
        if smooth_angle is not None:
            raise SceneError("smooth_angle applies to mesh files (built-in primitives have "
                             "their own normals)", "smooth_angle")
        return [(primitive(spec.pop("type"), **spec), None)]
    except SceneError as exc:
        raise exc.within(key) from None


def scene_from_dict(data: dict, base: Path = Path("."), source: str = "<scene>") -> Scene:
    """Build a Scene from the parsed TOML tables; mesh paths are relative to ``base``."""
    try:
        for k in data:
            if k not in TOP_LEVEL:
                raise SceneError(f"unknown table (expected {', '.join(TOP_LEVEL)})", k)
        render_in = dict(_table(data.get("render", {}), "render"))
        for k in ("pixel_shader", "vertex_shader"):  # paths relative to the scene file
            if isinstance(render_in.get(k), str):
                render_in[k] = str(base / render_in[k])
        render = _build(RenderSettings, render_in, "render")
        camera = _build(Camera, _table(data.get("camera", {}), "camera"), "camera")
        amb = _table(data.get("ambient", {}), "ambient")
        for k in amb:
            if k != "color":
                raise SceneError("unknown key (expected color)", f"ambient.{k}")
        lights_in = data.get("lights", [])
        if not isinstance(lights_in, list):
            raise SceneError("expected an array of tables ([[lights]])", "lights")
        lights = [_build(Light, _table(t, f"lights[{i}]"), f"lights[{i}]")
                  for i, t in enumerate(lights_in)]
        objects_in = data.get("objects", [])
        if not isinstance(objects_in, list):
            raise SceneError("expected an array of tables ([[objects]])", "objects")
        objects, cache = [], {}
        for i, t in enumerate(objects_in):
            key = f"objects[{i}]"
            t = dict(_table(t, key))
            if "mesh" not in t:
                raise SceneError("missing key", f"{key}.mesh")
            angle = t.pop("smooth_angle", None)
            groups = _mesh(t["mesh"], f"{key}.mesh", base, cache, angle)
            given = _table(t.pop("material", {}), f"{key}.material")
            given = {k: str(base / x) if k in MAP_KEYS and isinstance(x, str) else x
                     for k, x in given.items()}  # image paths relative to the scene file
            for mesh, from_file in groups:  # one object per material of the file
                one = dict(t, mesh=mesh)
                if len(groups) > 1:
                    one["name"] = f"{t.get('name') or ''}{mesh.name}"
                if from_file is not None or given:
                    # the scene's [objects.material] keys win over the file's
                    one["material"] = _build(Material, {**(from_file or {}), **given},
                                             f"{key}.material")
                objects.append(_build(Object, one, key, OBJECT_KEYS))
        kwargs = {"ambient": amb["color"]} if "color" in amb else {}
        try:
            notes = tuple(n for k, n in cache.items() if isinstance(k, Path))
            return Scene(render=render, camera=camera, lights=lights, objects=objects,
                         path=Path(source) if source != "<scene>" else None, notes=notes,
                         **kwargs)
        except SceneError as exc:
            if exc.key and exc.key.startswith("ambient"):
                raise SceneError(exc.message, "ambient.color") from None
            raise
    except SceneError as exc:
        raise SceneError(exc.message, f"{source}: {exc.key}" if exc.key else source) from None


def bundled_scenes() -> list[str]:
    """The scenes that ship with clshade, by name (``demo``, ``motion``, ...)."""
    return sorted(p.stem for p in scene_dir().glob("*.toml"))


def _scene_path(path: str | Path) -> Path:
    """``path`` itself, or where it does not exist and names a bundled scene (``"demo"``,
    ``"motion.toml"``), that scene's file."""
    p = Path(path)
    if not p.exists() and p.parent == Path(".") and p.stem in bundled_scenes() \
            and p.suffix in ("", ".toml"):
        return scene_dir() / f"{p.stem}.toml"
    return p


def load_scene(path: str | Path) -> Scene:
    """Read a scene file (TOML), or a bundled scene by name (``load_scene("demo")``; see
    bundled_scenes()).  Raises SceneError naming the file and key on bad input."""
    path = _scene_path(path)
    if path.is_dir():
        raise SceneError(f"{path} is a folder, not a scene file")
    if not path.is_file():
        raise SceneError(f"no such scene file: {path}")
    try:  # (a byte-order mark, as some editors write, is not TOML's but is harmless)
        data = tomllib.loads(path.read_text(encoding="utf-8-sig"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SceneError(f"{path}: not valid TOML: {exc}") from None
    return scene_from_dict(data, path.parent, str(path))
