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
"""

from __future__ import annotations

import numpy as np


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


def material_of(geometry) -> dict | None:
    """The material of a trimesh geometry's visual as Material fields (and its 'name'), or
    None where it has none (or only vertex or face colours)."""
    from trimesh.visual.material import PBRMaterial, SimpleMaterial

    m = getattr(getattr(geometry, "visual", None), "material", None)
    if isinstance(m, PBRMaterial):
        base = m.baseColorFactor
        base = (np.ones(3) if base is None else
                np.asarray(base, float)[:3] / (255.0 if np.asarray(base).dtype == np.uint8
                                               else 1.0))
        emissive = m.emissiveFactor
        out = pbr(base, m.metallicFactor, m.roughnessFactor,
                  None if emissive is None else np.asarray(emissive, float))
    elif isinstance(m, SimpleMaterial):
        out = _mtl(m)
    else:
        return None
    out["name"] = str(getattr(m, "name", "") or "")
    return out
