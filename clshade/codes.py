"""Every number the host passes a kernel to choose a behaviour, in one place.

Each table mirrors ``#define`` names in the kernel headers (``tests/test_codes.py`` reads the
headers and checks every value), so a kernel and its host can never disagree on a code.
"""

from __future__ import annotations

#: setup.cl's ``cull`` argument (clshade.h: CULL_NONE, CULL_BACK, CULL_FRONT)
CULL = {"none": 0, "back": 1, "front": 2}

#: Light.kind[0] and the 2-bit fields of LIGHT_KINDS (clshade.h: LIGHT_DIRECTIONAL, ...)
LIGHT_KIND = {"directional": 0, "point": 1, "spot": 2}

#: SHADOW_FILTER (shadow.h: SHADOW_HARD, SHADOW_PCF, SHADOW_BILINEAR, SHADOW_DISK, SHADOW_PCSS)
SHADOW_FILTER = {"hard": 0, "pcf": 1, "bilinear": 2, "disk": 3, "pcss": 4}

#: bits of TERMS (lighting.h: TERM_AMBIENT, TERM_DIFFUSE, TERM_SPECULAR)
TERM_AMBIENT, TERM_DIFFUSE, TERM_SPECULAR = 1, 2, 4
TERM_ALL = TERM_AMBIENT | TERM_DIFFUSE | TERM_SPECULAR

#: the terms each shading mode evaluates before the scene removes those that are zero
MODE_TERMS = {"phong": TERM_ALL, "blinn": TERM_ALL, "gouraud": TERM_ALL, "flat": TERM_ALL,
              "shadow": 0, "ambient": TERM_AMBIENT, "diffuse": TERM_DIFFUSE,
              "specular": TERM_SPECULAR}

#: SPECULAR_MODEL (lighting.h: SPECULAR_PHONG, SPECULAR_BLINN)
SPECULAR_MODEL = {"phong": 0, "blinn": 1}

#: gbuffer.cl's ``color_mode`` (COLOR_NONE, COLOR_PER_VERTEX, COLOR_PER_FACE)
COLOR_MODE = {"none": 0, "gouraud": 1, "flat": 2}

#: texture.h's wrap modes (WRAP_REPEAT, WRAP_CLAMP, WRAP_MIRROR), ObjectMaps.sampler
WRAP = {"repeat": 0, "clamp": 1, "mirror": 2}

#: TEXTURE_FILTER (texture.h: FILTER_NEAREST, FILTER_BILINEAR, FILTER_TRILINEAR,
#: FILTER_ANISOTROPIC)
TEXTURE_FILTER = {"nearest": 0, "bilinear": 1, "trilinear": 2, "anisotropic": 3}

#: ObjectMaps.maps.w flag bits (texture.h: MAPS_ALPHA_MASK)
MAPS_ALPHA_MASK = 1

#: texture level records' flag bits (texture.h: LEVEL_POW2_X, LEVEL_POW2_Y)
LEVEL_POW2_X, LEVEL_POW2_Y = 1, 2

#: (file, define prefix, table) for the check against the kernel headers
HEADER_CODES = [
    ("clshade.h", "CULL_", CULL),
    ("clshade.h", "LIGHT_", LIGHT_KIND),
    ("shadow.h", "SHADOW_", SHADOW_FILTER),
    ("lighting.h", "TERM_", {"ambient": TERM_AMBIENT, "diffuse": TERM_DIFFUSE,
                             "specular": TERM_SPECULAR}),
    ("lighting.h", "SPECULAR_", SPECULAR_MODEL),
    ("gbuffer.cl", "COLOR_", {"none": 0, "per_vertex": 1, "per_face": 2}),
    ("texture.h", "WRAP_", WRAP),
    ("texture.h", "FILTER_", TEXTURE_FILTER),
    ("texture.h", "MAPS_", {"alpha_mask": MAPS_ALPHA_MASK}),
    ("texture.h", "LEVEL_", {"pow2_x": LEVEL_POW2_X, "pow2_y": LEVEL_POW2_Y}),
]
