"""numpy structured dtypes mirroring the structs of kernels/clshade.h, and packers.

Sizes and offsets are checked against the OpenCL compiler's by tests/test_structs.py.
"""

from __future__ import annotations

import numpy as np

from ..codes import LEVEL_POW2_X, LEVEL_POW2_Y, LIGHT_KIND, MAPS_ALPHA_MASK, WRAP

ABI_VERSION = 4

_v4 = (np.float32, 4)
LIGHT = np.dtype([("position", *_v4), ("direction", *_v4), ("ambient", *_v4),
                  ("diffuse", *_v4), ("specular", *_v4), ("attenuation", *_v4),
                  ("spot", *_v4), ("shadow", *_v4), ("kind", np.int32, 4)])
SHADOW_FACE = np.dtype([("eye_to_clip", np.float32, 16), ("map", np.int32, 4), ("range", *_v4),
                        ("plane_to_clip", np.float32, 16)])
MATERIAL = np.dtype([("ambient", *_v4), ("diffuse", *_v4), ("specular", *_v4),
                     ("emission", *_v4), ("params", *_v4)])
OBJECT_XFORM = np.dtype([("modelview", np.float32, 16), ("normal", np.float32, 16)])
OBJECT_MOTION = np.dtype([("clip_start", np.float32, 16), ("clip_end", np.float32, 16)])
OBJECT_MAPS = np.dtype([("maps", np.int32, 4), ("sampler", np.int32, 4), ("uv", *_v4),
                        ("alpha", *_v4)])
TRI_SETUP = np.dtype([("xy01", np.int32, 4), ("xy2f", np.int32, 4), ("bbox", np.int32, 4),
                      ("depth", *_v4), ("invw", *_v4), ("bary0", *_v4), ("bary1", *_v4),
                      ("bary2", *_v4)])


def _light_record(light) -> np.ndarray:
    """The parts of a light's Light record that do not depend on the camera (kept on the
    light, which never changes)."""
    r = light.__dict__.get("_record")
    if r is None:
        r = np.zeros((), LIGHT)
        r["ambient"][:3], r["diffuse"][:3], r["specular"][:3] = (
            light.ambient, light.diffuse, light.specular)
        r["attenuation"][:3] = light.attenuation
        r["spot"][:2] = np.cos(np.radians([light.inner_cone, light.outer_cone]))
        r["kind"][0] = LIGHT_KIND[light.type]
        object.__setattr__(light, "_record", r)
    return r


def pack_lights(lights, view: np.ndarray, faces: dict | None = None) -> np.ndarray:
    """Light[] in eye space: positions and directions transformed by the view matrix.

    ``faces`` maps a light's index to (first ShadowFace index, face count, PCSS size term).
    """
    out = np.zeros(max(1, len(lights)), LIGHT)
    if not lights:
        return out
    n = len(lights)
    out[:n] = [_light_record(light) for light in lights]
    pos = np.ones((n, 4))
    pos[:, :3] = [light.position for light in lights]
    out["position"][:n] = pos @ view.T
    out["position"][:n, 3] = 1.0
    d = np.array([light.direction for light in lights], float) @ view[:3, :3].T
    out["direction"][:n, :3] = d / np.linalg.norm(d, axis=1, keepdims=True)
    kind, shadow = out["kind"], out["shadow"]  # (field views: a record's own is slower)
    for i, (first, count, size_term) in (faces or {}).items():
        light = lights[i]
        kind[i, 1], kind[i, 2] = first, count
        shadow[i] = (light.shadow_bias, light.shadow_slope_bias, light.shadow_normal_offset,
                     size_term)
    return out


def _material_record(m) -> np.ndarray:
    """A material's Material record, receiving shadows (kept on the material, which never
    changes)."""
    r = m.__dict__.get("_record")
    if r is None:
        r = np.zeros((), MATERIAL)
        r["ambient"][:3], r["diffuse"][:3] = m.ambient, m.diffuse
        r["specular"][:3], r["emission"][:3] = m.specular, m.emission
        r["params"][0] = m.shininess
        r["params"][1] = 1.0
        object.__setattr__(m, "_record", r)
    return r


def pack_materials(materials) -> np.ndarray:
    out = np.zeros(max(1, len(materials)), MATERIAL)
    if materials:
        out[:len(materials)] = [_material_record(m) for m in materials]
    return out


def pack_receive(materials: np.ndarray, receive: list[bool]) -> np.ndarray:
    """Set each material's receive-shadows flag (Material.params.y)."""
    if receive:
        materials["params"][:len(receive), 1] = np.array(receive, bool)
    return materials


def shadow_size_term(light) -> float:
    """Light.shadow.w: the PCSS light size, a diameter (point, spot) or tan(angular
    diameter) (directional)."""
    return float(np.tan(np.radians(light.light_size)) if light.type == "directional"
                 else light.light_size)


def pack_shadow_faces(face_lists, inv_view: np.ndarray):
    """ShadowFace[] for lists of shadow-map faces (clshade.shadows.frusta.ShadowFace, one list per
    shadow-casting light, in order), the atlas laid out face after face.  Returns the records
    and, per list, (first record, record count, first texel)."""
    flat, spans, offset = [], [], 0
    for faces in face_lists:
        spans.append((len(flat), len(faces), offset))
        for f in faces:
            flat.append((f, offset))
            offset += f.width * f.height
    rec = np.zeros(max(1, len(flat)), SHADOW_FACE)
    # (field views: a record's own is slower)
    e2c, p2c, maps, ranges = (rec[k] for k in ("eye_to_clip", "plane_to_clip", "map", "range"))
    if not flat:
        return rec, spans
    m = np.stack([f.proj @ f.view @ inv_view for f, _ in flat])
    n = len(flat)
    e2c[:n] = m.reshape(n, 16)
    p2c[:n] = np.linalg.inv(m).transpose(0, 2, 1).reshape(n, 16)  # planes go by M^-T
    for i, (f, off) in enumerate(flat):
        maps[i] = (off, f.width, f.height, 1 if f.ortho else 0)
        ranges[i] = (f.near, f.far, f.texel_scale(), 0.0)
    return rec, spans


def mat4(*matrices) -> np.ndarray:
    """Row-major 4x4 matrices as float32[n, 16]: the layout of ``Mat4`` (clshade.h), for a
    ``__global const Mat4 *`` argument."""
    return np.stack([np.asarray(m, np.float64).reshape(16) for m in matrices]).astype(np.float32)


def distinct_textures(materials) -> list:
    """The textures of ``materials`` (base, specular, emission maps), each once, in order."""
    seen: dict = {}
    for m in materials:
        for t in m.maps:
            if t is not None:
                seen.setdefault(id(t), t)
    return list(seen.values())


def pack_object_maps(materials, textures: list) -> np.ndarray:
    """ObjectMaps[] (texture.h) of each object's material; ``textures`` as distinct_textures
    gives them (their indices into the packed 'tex')."""
    index = {id(t): i for i, t in enumerate(textures)}
    out = np.zeros(max(1, len(materials)), OBJECT_MAPS)
    out["maps"][:, :3] = -1
    out["uv"][:, :2] = 1.0
    for i, m in enumerate(materials):
        r = out[i]
        r["maps"][:3] = [-1 if t is None else index[id(t)] for t in m.maps]
        r["maps"][3] = MAPS_ALPHA_MASK if m.alpha_cutoff is not None else 0
        r["sampler"][:2] = WRAP[m.texture_wrap]
        r["uv"] = [*m.uv_scale, *m.uv_offset]
        r["alpha"][0] = m.alpha_cutoff or 0.0
    return out


def _pow2(n: int) -> int:
    return int(n & (n - 1) == 0)


def pack_textures(textures: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(tex int4[], levels int4[], texels float4[]) of texture.h for ``textures``."""
    tex = np.zeros((max(1, len(textures)), 4), np.int32)
    levels, chunks, first = [], [], 0
    for i, t in enumerate(textures):
        tex[i, :2] = len(levels), len(t.levels)
        for a in t.levels:
            h, w = a.shape[:2]
            levels.append((first, w, h, _pow2(w) * LEVEL_POW2_X | _pow2(h) * LEVEL_POW2_Y))
            chunks.append(a.reshape(-1, 4))
            first += w * h
    lv = np.array(levels or [(0, 1, 1, 0)], np.int32).reshape(-1, 4)
    texels = (np.concatenate(chunks) if chunks else np.ones((1, 4), np.float32))
    return tex, lv, np.ascontiguousarray(texels, np.float32)
