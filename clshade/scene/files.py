"""Mesh files through trimesh: their triangles and normals (creased where a file has none),
their materials, and one clear error for a file that is not what it says."""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path

import numpy as np

from .. import validate as v
from ..errors import SceneError
from .materials import material_of, mtl_libraries, mtl_maps
from .meshes import PRIMITIVES, Mesh, smooth_normals

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".gltf", ".glb", ".off")


#: where a file has no normals, faces meeting at up to this many degrees share smooth ones
DEFAULT_SMOOTH_ANGLE = 30.0


def _read_parts(path: Path) -> list:
    """The (trimesh.Trimesh, node transform) parts of a mesh file, checked."""
    import trimesh

    if path.is_dir():
        raise SceneError(f"{path} is a folder, not a mesh file")
    if not path.is_file():
        raise SceneError(f"no such mesh file: {path}" + _primitive_hint(path))
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise SceneError(f"{path}: unsupported mesh format {path.suffix!r} "
                         f"(expected {', '.join(MESH_SUFFIXES)})")
    kind = _not_a_mesh(path)
    if kind:
        raise SceneError(f"{path}: {kind}, not a mesh")
    if path.suffix.lower() == ".obj":
        _check_mtllib(path)
    try:  # numpy's warnings on NaN or huge vertices: the checks say it in one line
        with _quiet():
            loaded = trimesh.load(str(path), process=False)
    except ImportError:  # a reader trimesh could not load for what it took the file to be
        raise SceneError(f"{path}: {_unreadable(path)}") from None
    except Exception as exc:  # trimesh raises many kinds on corrupt files
        raise SceneError(f"{path}: {_unreadable(path)} ({_first_line(exc)})") from None
    if isinstance(loaded, trimesh.Trimesh):
        parts = [(loaded, np.eye(4))]
    elif isinstance(loaded, trimesh.Scene):
        parts = []
        for node in sorted(loaded.graph.nodes_geometry, key=str):  # (an order of its own)
            xf, geom_name = loaded.graph[node]
            g = loaded.geometry[geom_name]
            if isinstance(g, trimesh.Trimesh):
                parts.append((g, xf))
    else:
        parts = []
    if not parts:
        raise SceneError(f"{path}: no triangles in it: {_unreadable(path)}")
    return parts


def _build(path: Path, parts: list, smooth_angle: float, name: str) -> Mesh:
    """One Mesh of the parts, in the file's units (node transforms applied)."""
    try:
        with _quiet():
            ps, ns, fs, cs, us = _merge_parts(parts, smooth_angle, _linear_colours(path))
            colours = (None if all(c is None for c in cs) else np.concatenate(
                [np.ones_like(p) if c is None else c for p, c in zip(ps, cs, strict=True)]))
            uvs = (None if all(u is None for u in us) else np.concatenate(
                [np.zeros((len(p), 2)) if u is None else u for p, u in zip(ps, us, strict=True)]))
            return Mesh(np.concatenate(ps), np.concatenate(ns), np.concatenate(fs), name,
                        colours, uvs)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc}") from None
    except Exception as exc:  # trimesh's processing of data it read but cannot use
        raise SceneError(f"{path}: {_unreadable(path)} ({_first_line(exc)})") from None


def load_mesh(path: str | Path, smooth_angle: float = DEFAULT_SMOOTH_ANGLE) -> Mesh:
    """Load a mesh file through trimesh, keeping its normals.  Where it has none (an STL, an
    OBJ without vn), faces meeting at up to ``smooth_angle`` degrees share smooth normals and
    sharper edges stay creased (0: every face flat, 180: everything smooth).

    A multi-part file (glTF scene, OBJ with groups) is flattened with its node transforms;
    load_mesh_groups() keeps its materials apart.
    """
    smooth_angle = v.number(smooth_angle, "smooth_angle", lo=0.0, hi=180.0)
    path = Path(path)
    return _build(path, _read_parts(path), smooth_angle, path.name)


def load_mesh_groups(path: str | Path, smooth_angle: float = DEFAULT_SMOOTH_ANGLE
                     ) -> list[tuple[Mesh, dict | None]]:
    """A mesh file's parts grouped by material, by the file's node names: (Mesh, the material's
    fields as clshade's Material takes them, or None where the file gives none).  glTF
    metallic-roughness and OBJ/MTL materials are mapped as docs/scene-format.md says."""
    smooth_angle = v.number(smooth_angle, "smooth_angle", lo=0.0, hi=180.0)
    path = Path(path)
    groups: dict = {}
    parts = _read_parts(path)
    maps = mtl_maps(path) if path.suffix.lower() == ".obj" else {}
    images: dict = {}
    for g, xf in parts:
        mat = material_of(g, maps, images)
        key = None if mat is None else (mat.pop("name", ""), tuple(sorted(mat.items())))
        groups.setdefault(key, []).append((g, xf))
    out = []
    for key, parts in groups.items():
        label = f"{path.name}[{key[0]}]" if key and key[0] else path.name
        out.append((_build(path, parts, smooth_angle, label),
                    None if key is None else dict(key[1])))
    return out


def _check_mtllib(path: Path) -> None:
    """An OBJ's material libraries must be there (trimesh drops a missing one silently)."""
    for lib in mtl_libraries(path):
        if not lib.is_file():
            raise SceneError(f"{path}: its material library {lib.relative_to(path.parent)} "
                             f"is not in {path.parent}")


def _unreadable(path: Path) -> str:
    return (f"cannot read it as a mesh ({path.suffix[1:].upper()}): truncated, or another "
            "kind of file")


def _first_line(exc: Exception) -> str:
    return (str(exc).splitlines() or [type(exc).__name__])[0]


@contextlib.contextmanager
def _quiet():
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        yield


def _crease_split(p: np.ndarray, f: np.ndarray, angle: float):
    """Vertices welded where faces meet at less than ``angle`` degrees and kept apart across
    sharper edges (trimesh's smooth_shade), the faces in their order: smoothing them gives
    round surfaces round normals and leaves a cube's faces flat."""
    import trimesh

    welded = trimesh.Trimesh(p, f, process=False)
    welded.merge_vertices()
    wp = np.asarray(welded.vertices, dtype=np.float64)
    wf = np.asarray(welded.faces, dtype=np.int64).reshape(-1, 3)
    if angle >= 180.0 or not len(wf):
        return wp, wf
    if angle <= 0.0:  # every face on its own: three corners of its own each
        return wp[wf].reshape(-1, 3), np.arange(3 * len(wf), dtype=np.int64).reshape(-1, 3)
    split = trimesh.graph.smooth_shade(welded, angle=np.radians(angle), facet_minarea=None)
    sp = np.asarray(split.vertices, dtype=np.float64)
    sf = np.asarray(split.faces, dtype=np.int64).reshape(-1, 3)
    if len(sf) != len(wf):
        return wp, wf
    # smooth_shade regroups the faces: put them back in the file's order, matched by corners
    key_w, key_s = wp[wf].reshape(-1, 9), sp[sf].reshape(-1, 9)
    out = np.empty_like(sf)
    out[np.lexsort(key_w.T[::-1])] = sf[np.lexsort(key_s.T[::-1])]
    return sp, out


def _linear_colours(path: Path) -> bool:
    """Whether a file's vertex colours are linear (glTF's COLOR_0) or sRGB-encoded bytes (PLY,
    OFF and OBJ colours, as image editors and scanners write them)."""
    return path.suffix.lower() in (".gltf", ".glb")


def vertex_colours(m, linear: bool) -> np.ndarray | None:
    """A trimesh geometry's per-vertex colours as linear RGB in [0, 1] (None: it has none)."""
    visual = getattr(m, "visual", None)
    if getattr(visual, "kind", None) != "vertex":
        return None
    c = np.asarray(visual.vertex_colors, dtype=np.float64)[:, :3] / 255.0
    if not linear:  # the sRGB transfer function, undone (IEC 61966-2-1)
        c = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return np.clip(c, 0.0, 1.0)


def texture_coordinates(m) -> np.ndarray | None:
    """A trimesh geometry's per-vertex texture coordinates (V, 2), bottom-left origin as
    trimesh gives them (it turns glTF's top-left ones over), or None."""
    visual = getattr(m, "visual", None)
    if getattr(visual, "kind", None) != "texture":
        return None
    uv = getattr(visual, "uv", None)
    if uv is None:
        return None
    uv = np.asarray(uv, dtype=np.float64).reshape(len(uv), -1)[:, :2]
    return uv if uv.shape[1] == 2 and np.isfinite(uv).all() else None


def _merge_parts(parts, smooth_angle: float, linear_colours: bool = False):
    """Positions, normals, faces, vertex colours and texture coordinates (or None) of each
    (trimesh, transform) part, in world units."""

    ps, ns, fs, cs, us, base = [], [], [], [], [], 0
    for m, xf in parts:
        p = np.asarray(m.vertices, dtype=np.float64)
        f = np.asarray(m.faces, dtype=np.int64).reshape(-1, 3)
        if len(f) and (f.min() < 0 or f.max() >= len(p)):
            bad = int(f.max() if f.max() >= len(p) else f.min())
            raise SceneError(f"a face refers to vertex {bad}, but there are {len(p)} "
                             "vertices (a corrupt file?)")
        colours = vertex_colours(m, linear_colours)
        if colours is not None and len(colours) != len(p):
            colours = None
        uv = texture_coordinates(m)
        if uv is not None and len(uv) != len(p):
            uv = None
        if "vertex_normals" in m._cache:  # normals that came with the file
            n = np.asarray(m.vertex_normals, dtype=np.float64)
        elif colours is not None or uv is not None:
            # welding would merge vertices of different colours or texture coordinates
            n = smooth_normals(p, f) if len(f) else np.zeros_like(p)
        else:  # a triangle soup (STL) or no normals: weld, split at creases, smooth
            p, f = _crease_split(p, f, smooth_angle)
            n = smooth_normals(p, f) if len(f) else np.zeros_like(p)
        p = p @ xf[:3, :3].T + xf[:3, 3]
        n = n @ np.linalg.inv(xf[:3, :3])  # inverse-transpose, applied to row vectors
        if np.linalg.det(xf[:3, :3]) < 0:  # a mirroring node: wind the triangles back
            f = f[:, [0, 2, 1]]
        ps.append(p)
        ns.append(n)
        fs.append(f + base)
        cs.append(colours)
        us.append(uv)
        base += len(p)
    return ps, ns, fs, cs, us


_MAGIC = [(b"\x89PNG", "a PNG image"), (b"\xff\xd8\xff", "a JPEG image"), (b"GIF8", "a GIF image"),
          (b"%PDF", "a PDF document"), (b"PK\x03\x04", "a ZIP archive"),
          (b"\x7fELF", "a program")]


def _not_a_mesh(path: Path) -> str | None:
    """What a file is, where its first bytes say it is a common kind of non-mesh file."""
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError as exc:
        raise SceneError(f"{path}: cannot read: {exc.strerror}") from None
    if not head:
        return "an empty file"
    return next((what for magic, what in _MAGIC if head.startswith(magic)), None)


def _primitive_hint(path: Path) -> str:
    """For a missing file that looks like a misspelt primitive: the closest built-in name."""
    import difflib

    name = path.name
    if path.suffix:
        return ""
    close = difflib.get_close_matches(name.lower(), list(PRIMITIVES), n=1, cutoff=0.6)
    hint = f"; did you mean the primitive {close[0]!r}?" if close else ""
    return f" (and no built-in primitive of that name{hint} Primitives: {', '.join(PRIMITIVES)})"


def unused_in_file(path: Path) -> list[str]:
    """What a mesh file holds that clshade does not use (normal maps, animations, skins, a
    glTF's cameras and lights, alpha blending, an MTL's bump and transparency...), in words;
    empty where nothing is dropped."""
    suffix = path.suffix.lower()
    try:
        if suffix in (".gltf", ".glb"):
            return _unused_gltf(_gltf_json(path))
        if suffix == ".obj":
            return _unused_mtl(path)
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return []  # (the file read as a mesh: what it holds besides is not worth an error)
    return []


def _gltf_json(path: Path) -> dict:
    import json
    import struct

    data = path.read_bytes()
    if data[:4] == b"glTF":  # GLB: 12-byte header, then the JSON chunk
        length, kind = struct.unpack_from("<II", data, 12)
        if kind != 0x4E4F534A:
            return {}
        return json.loads(data[20:20 + length].decode("utf-8"))
    return json.loads(data.decode("utf-8-sig"))


def _unused_gltf(g: dict) -> list[str]:
    out = []
    for key, what in (("animations", "animation"), ("skins", "skin"), ("cameras", "camera")):
        n = len(g.get(key) or [])
        if n:
            out.append(f"{n} {what}{'s' if n > 1 else ''}")
    lights = (g.get("extensions") or {}).get("KHR_lights_punctual", {}).get("lights") or []
    if lights:
        out.append(f"{len(lights)} light{'s' if len(lights) > 1 else ''} (KHR_lights_punctual)")
    mats = g.get("materials") or []
    for key, what in (("normalTexture", "normal maps"), ("occlusionTexture", "occlusion maps")):
        if any(key in m for m in mats):
            out.append(what)
    if any("metallicRoughnessTexture" in (m.get("pbrMetallicRoughness") or {}) for m in mats):
        out.append("metallic-roughness maps (the factors are used)")
    if any(str(m.get("alphaMode", "")).upper() == "BLEND" for m in mats):
        out.append("alpha blending (drawn opaque)")
    if any(s.get(k, 10497) != 10497 for s in g.get("samplers") or [] for k in ("wrapS", "wrapT")):
        out.append("sampler wrap modes (textures repeat unless the scene sets texture_wrap)")
    ext = sorted(set(g.get("extensionsUsed") or []) - {"KHR_lights_punctual",
                                                       "KHR_materials_emissive_strength"})
    if ext:
        out.append("extensions " + ", ".join(ext))
    return out


#: MTL keys clshade reads (the rest are reported as not used)
_MTL_USED = {"newmtl", "ka", "kd", "ks", "ke", "ns", "map_kd", "map_ks", "map_ke", "illum"}


def _unused_mtl(obj: Path) -> list[str]:
    seen: set[str] = set()
    for lib in mtl_libraries(obj):
        for line in lib.read_text(encoding="utf-8", errors="replace").splitlines():
            words = line.split()
            if not words or words[0].startswith("#"):
                continue
            key = words[0].lower()
            if key in ("d", "tr"):
                try:
                    opaque = float(words[1]) == (1.0 if key == "d" else 0.0)
                except (IndexError, ValueError):
                    opaque = False
                if not opaque:
                    seen.add("transparency (d, Tr: drawn opaque)")
            elif key in ("bump", "map_bump", "norm"):
                seen.add("bump and normal maps")
            elif key not in _MTL_USED:
                seen.add(words[0])
    return sorted(seen)
