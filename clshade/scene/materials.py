"""A mesh file's materials as clshade's Phong material (OpenGL's m_a, m_d, m_s, m_e, s).

glTF metallic-roughness (base colour c, metallic m, roughness r, emissive e; glTF's defaults
1, 1, 1 where a file leaves them out):

    diffuse  = c (1 - m)            ambient = diffuse
    specular = 0.04 (1 - m) + c m   (the reflectance at normal incidence, F0)
    shininess = 2 / r^4 - 2         (the Blinn-Phong exponent of a GGX lobe of alpha = r^2;
                                     1 .. 10000)
    emission = e

OBJ/MTL: Ka, Kd, Ks, Ke and Ns as ambient, diffuse, specular, emission and shininess; a key
the file leaves out keeps clshade's (and the MTL format's) default.  Colours are taken as
linear values.  The alpha of a glTF base colour and MTL's d (transparency) are not used.

Textures: glTF's baseColorTexture and emissiveTexture (sRGB), with alphaMode MASK as an
alpha mask at alphaCutoff (0.5 where left out); MTL's map_Kd and map_Ke (sRGB) and map_Ks
(linear).  The texel multiplies the colour it maps (glTF's factor times texture).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import SceneError
from .textures import load_texture, texture_from_image


def _rgb(values) -> tuple[float, float, float] | None:
    """Three numbers from a list that may hold strings (trimesh's MTL kwargs do)."""
    try:
        out = tuple(float(x) for x in list(values)[:3])
    except (TypeError, ValueError):
        return None
    return out if len(out) == 3 and all(np.isfinite(out)) else None


def _clamp(c, lo=0.0):
    return tuple(max(lo, float(x)) for x in c)


def pbr(base, metallic, roughness, emissive) -> dict:
    """The Phong fields of a glTF metallic-roughness material (see the module's doc)."""
    c = np.clip(np.asarray(base, float)[:3], 0.0, None)
    m = float(np.clip(1.0 if metallic is None else metallic, 0.0, 1.0))
    r = float(np.clip(1.0 if roughness is None else roughness, 0.0, 1.0))
    diffuse = tuple(c * (1.0 - m))
    out = {"diffuse": diffuse, "ambient": diffuse,
           "specular": tuple(0.04 * (1.0 - m) + c * m),
           "shininess": float(np.clip(2.0 / max(r, 1e-3) ** 4 - 2.0, 1.0, 10000.0))}
    if emissive is not None:
        out["emission"] = _clamp(emissive[:3])
    return {k: tuple(round(float(x), 6) for x in val) if isinstance(val, tuple)
            else round(val, 6) for k, val in out.items()}


def _mtl(m) -> dict:
    raw = getattr(m, "kwargs", None) or {}
    out = {}
    for key, field in (("ka", "ambient"), ("kd", "diffuse"), ("ks", "specular"),
                       ("ke", "emission")):
        if key in raw and _rgb(raw[key]) is not None:
            out[field] = _clamp(_rgb(raw[key]))
    if "ns" in raw:
        try:
            out["shininess"] = float(np.clip(float(raw["ns"]), 0.0, 10000.0))
        except (TypeError, ValueError):
            pass
    if not raw:  # a material trimesh made without MTL values: its colours (0 .. 255)
        for field in ("ambient", "diffuse", "specular"):
            val = getattr(m, field, None)
            if val is not None:
                out[field] = tuple(float(x) / 255.0 for x in np.asarray(val)[:3])
    return out


def _image_texture(image, name: str, srgb: bool, images: dict):
    """A Texture of a Pillow image a file held, made once per image and colour space."""
    key = (id(image), srgb)
    if key not in images:
        images[key] = (image, texture_from_image(image, name, srgb))  # (held: id stays)
    return images[key][1]


def _pbr_maps(m, out: dict, images: dict) -> None:
    """A glTF material's base-colour and emissive textures and its alpha mask."""
    name = str(getattr(m, "name", "") or "material")
    if m.baseColorTexture is not None:
        out["texture"] = _image_texture(m.baseColorTexture, f"{name} baseColorTexture", True,
                                        images)
        if str(m.alphaMode or "").upper() == "MASK":
            cut = 0.5 if m.alphaCutoff is None else float(m.alphaCutoff)
            out["alpha_cutoff"] = float(np.clip(cut, 1e-6, 1.0))
    if m.emissiveTexture is not None and "emission" in out:
        out["emission_texture"] = _image_texture(m.emissiveTexture,
                                                 f"{name} emissiveTexture", True, images)


def _mtl_textures(maps: dict, out: dict) -> None:
    """An MTL material's map_Kd, map_Ks and map_Ke, read by clshade (not trimesh, which
    drops a missing or unreadable image without a word)."""
    for key, field, srgb in (("map_kd", "texture", True), ("map_ks", "specular_texture",
                                                           False),
                             ("map_ke", "emission_texture", True)):
        if key in maps:
            mtl, image = maps[key]
            try:
                out[field] = load_texture(image, srgb)
            except SceneError as exc:
                raise SceneError(f"{mtl}: {key[:4]}{key[4:].title()}: {exc.message}") from None


def material_of(geometry, mtl: dict | None = None, images: dict | None = None
                ) -> dict | None:
    """The material of a trimesh geometry's visual as Material fields (and its 'name'), or
    None where it has none (or only vertex or face colours).  ``mtl``: mtl_maps() of an
    OBJ; ``images``: where a file's images are made textures once."""
    from trimesh.visual.material import PBRMaterial, SimpleMaterial

    images = {} if images is None else images
    m = getattr(getattr(geometry, "visual", None), "material", None)
    if isinstance(m, PBRMaterial):
        base = m.baseColorFactor
        base = (np.ones(3) if base is None else
                np.asarray(base, float)[:3] / (255.0 if np.asarray(base).dtype == np.uint8
                                               else 1.0))
        emissive = m.emissiveFactor
        out = pbr(base, m.metallicFactor, m.roughnessFactor,
                  None if emissive is None else np.asarray(emissive, float))
        _pbr_maps(m, out, images)
    elif isinstance(m, SimpleMaterial):
        out = _mtl(m)
        _mtl_textures((mtl or {}).get(str(getattr(m, "name", "") or ""), {}), out)
    else:
        return None
    out["name"] = str(getattr(m, "name", "") or "")
    return out


def mtl_libraries(obj: Path) -> list[Path]:
    """The material libraries an OBJ names (its 'mtllib' lines), beside it."""
    with open(obj, encoding="utf-8", errors="replace") as f:
        return [obj.parent / n for line in f if line.startswith("mtllib")
                for n in line.split()[1:]]


def mtl_maps(obj: Path) -> dict:
    """{material name: {map key (lower case): (the .mtl file, image path)}} of an OBJ's
    material libraries, for map_Kd, map_Ks and map_Ke (options such as -s or -o before the
    file name are skipped; the last word is the file)."""
    out: dict = {}
    for mtl in mtl_libraries(obj):
        current = None
        for line in mtl.read_text(encoding="utf-8", errors="replace").splitlines():
            words = line.split()
            if not words:
                continue
            key = words[0].lower()
            if key == "newmtl":
                current = out.setdefault(" ".join(words[1:]), {})
            elif key in ("map_kd", "map_ks", "map_ke") and current is not None \
                    and len(words) > 1:
                current[key] = (mtl, mtl.parent / words[-1])
    return out
