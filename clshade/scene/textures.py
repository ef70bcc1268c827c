"""Texture images: read through Pillow, decoded to linear RGBA floats, with their mip levels.

A Texture holds every level of its mip chain as float32 (h, w, 4) arrays, level 0 first,
each half the size of the one before (rounded down, at least 1) down to 1 x 1.  Levels are
made at load, in linear light, by Pillow's box filter (each texel of a level the area
average of the texels of the level above it covers), so a minified texture averages what
the eye would.  Colour maps (base colour, emission) are sRGB-encoded in files and decoded
here (IEC 61966-2-1); data maps (specular) are taken as they are.  Alpha is linear.

Texture coordinates follow OpenGL and OBJ: (0, 0) is the image's bottom-left corner, u runs
right and v up; texel (i, j) of a w x h level (row j from the top) has its centre at
u = (i + 0.5) / w, v = 1 - (j + 0.5) / h.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..codes import TEXTURE_FILTER, WRAP
from ..errors import SceneError

#: the largest side of a texture, in texels
MAX_TEXTURE_SIZE = 16384
WRAP_MODES = tuple(WRAP)
FILTER_MODES = tuple(TEXTURE_FILTER)
ANISOTROPY = (2, 4, 8, 16)


@dataclass(frozen=True, eq=False)
class Texture:
    """A texture's mip levels, float32 (h, w, 4) linear RGBA, level 0 first (read-only)."""

    levels: tuple
    name: str = ""
    srgb: bool = True

    def __post_init__(self) -> None:
        for a in self.levels:
            a.setflags(write=False)

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of level 0."""
        h, w = self.levels[0].shape[:2]
        return w, h

    @property
    def texel_count(self) -> int:
        return sum(a.shape[0] * a.shape[1] for a in self.levels)

    @property
    def has_alpha(self) -> bool:
        """Whether any texel of level 0 is not opaque."""
        cached = self.__dict__.get("_has_alpha")
        if cached is None:
            cached = bool((self.levels[0][..., 3] < 1.0).any())
            object.__setattr__(self, "_has_alpha", cached)
        return cached


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function undone (IEC 61966-2-1), for values in [0, 1]."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def mip_levels(level0: np.ndarray) -> list[np.ndarray]:
    """The mip chain of a float32 (h, w, 4) image, level 0 first, down to 1 x 1."""
    from PIL import Image

    levels = [np.ascontiguousarray(level0, np.float32)]
    h, w = level0.shape[:2]
    while w > 1 or h > 1:
        w, h = max(1, w // 2), max(1, h // 2)
        above = levels[-1]
        chans = [np.asarray(Image.fromarray(np.ascontiguousarray(above[..., c]), "F")
                            .resize((w, h), Image.Resampling.BOX)) for c in range(4)]
        levels.append(np.ascontiguousarray(np.stack(chans, -1), np.float32))
    return levels


def texture_from_image(image, name: str = "", srgb: bool = True) -> Texture:
    """A Texture of a Pillow image (any mode; converted to RGBA): its colour channels
    decoded from sRGB where ``srgb``, then its mip levels."""
    w, h = image.size
    if w < 1 or h < 1:
        raise SceneError(f"{name or 'texture'}: an empty image")
    if max(w, h) > MAX_TEXTURE_SIZE:
        raise SceneError(f"{name or 'texture'}: {w}x{h} texels; the largest texture side is "
                         f"{MAX_TEXTURE_SIZE}")
    if image.mode in ("I;16", "I;16B", "I;16L", "I"):  # 16-bit grey: keep its precision
        g = np.asarray(image, np.float64) / (65535.0 if image.mode.startswith("I;16")
                                             else max(1.0, float(np.asarray(image).max())))
        rgba = np.concatenate([np.repeat(g[..., None], 3, -1), np.ones((h, w, 1))], -1)
    else:
        rgba = np.asarray(image.convert("RGBA"), np.float64) / 255.0
    if srgb:
        rgba[..., :3] = srgb_to_linear(rgba[..., :3])
    # (rows stay top first: texel row j is image row j, as texture.h reads them)
    return Texture(tuple(mip_levels(rgba.astype(np.float32))), name, srgb)


_CACHE: dict = {}


def load_texture(path: str | Path, srgb: bool = True, key: str | None = None) -> Texture:
    """Read an image file (PNG, JPEG, ... anything Pillow reads) as a Texture.  A missing or
    unreadable file raises SceneError naming the file (and ``key``).  Cached by path, size,
    modification time and ``srgb``."""
    from PIL import Image, UnidentifiedImageError

    path = Path(path)
    if path.is_dir():
        raise SceneError(f"{path} is a folder, not a texture image", key)
    if not path.is_file():
        raise SceneError(f"no such texture file: {path}", key)
    st = path.stat()
    ck = (str(path.resolve()), st.st_size, st.st_mtime_ns, srgb)
    if ck in _CACHE:
        return _CACHE[ck]
    try:
        with warnings.catch_warnings():  # (a big image's warning: the size check says it)
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                im.load()
                tex = texture_from_image(im, path.name, srgb)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc.message.split(': ', 1)[-1]}", key) from None
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        why = "truncated, or another kind of file"
        if isinstance(exc, OSError) and exc.strerror:
            why = exc.strerror
        raise SceneError(f"{path}: cannot read it as an image ({why})", key) from None
    except Image.DecompressionBombError:
        raise SceneError(f"{path}: too many pixels for a texture", key) from None
    if len(_CACHE) > 64:
        _CACHE.clear()
    _CACHE[ck] = tex
    return tex


def parse_texture_filter(value, key: str = "texture_filter") -> str:
    """nearest | bilinear | trilinear | anisotropic | anisotropic:N (N in 2, 4, 8, 16;
    anisotropic alone is 8), normalised ("anisotropic:8")."""
    if not isinstance(value, str):
        raise SceneError(f"expected a string ({', '.join(FILTER_MODES)}), got {value!r}", key)
    name, _, arg = value.strip().lower().partition(":")
    if name not in FILTER_MODES:
        raise SceneError(f"unknown texture filter {value!r} (expected nearest, bilinear, "
                         "trilinear, anisotropic or anisotropic:N)", key)
    if name != "anisotropic":
        if arg:
            raise SceneError(f"{name} takes no number (only anisotropic:N does)", key)
        return name
    try:
        n = int(arg) if arg else 8
    except ValueError:
        n = -1
    if n not in ANISOTROPY:
        raise SceneError(f"anisotropic:N takes N in {', '.join(map(str, ANISOTROPY))}, got "
                         f"{arg!r}", key)
    return f"anisotropic:{n}"


def filter_code(mode: str) -> tuple[int, int]:
    """(TEXTURE_FILTER, TEXTURE_ANISO) of texture.h for a parsed filter mode."""
    name, _, arg = mode.partition(":")
    return TEXTURE_FILTER[name], int(arg) if arg else 1
