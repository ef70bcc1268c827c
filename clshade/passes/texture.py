"""The texture stage (kernels/texture.cl): every sample's texture coordinates looked up in
its object's maps, the base colour into 'color' (which tints the material, or multiplies
the Gouraud or flat colour), the specular and emission maps into 'gb_maps'."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..frame.graph import Pass
from ..gpu import structs
from ..scene.textures import filter_code


def is_textured(scene) -> bool:
    """Whether any object's material has a texture map."""
    return any(o.material.textured for o in scene.objects)


def has_surface_maps(scene) -> bool:
    """Whether any material has a specular or emission map (read by shade_pixels_mapped)."""
    return any(o.material.specular_texture is not None or o.material.emission_texture
               is not None for o in scene.objects)


def has_alpha_masks(scene) -> bool:
    """Whether any material cuts its surface out by an alpha mask."""
    return any(o.material.alpha_cutoff is not None for o in scene.objects)


#: what a rasteriser pass reads to test alpha masks (with 'object_maps', staged)
MASK_READS = ("uvs", "tex", "tex_levels", "texels")


def mask_buffers(fc) -> tuple | None:
    """The alpha-masked fine raster's buffers (RasterJob.alpha), None without masks."""
    if not has_alpha_masks(fc.scene):
        return None
    return (fc.buf("uvs"), fc.buf("object_maps"), fc.buf("tex"), fc.buf("tex_levels"),
            fc.buf("texels"))


def texture_defines(settings) -> dict:
    code, aniso = filter_code(settings.texture_filter)
    return {"TEXTURE_FILTER": code, "TEXTURE_ANISO": aniso}


def stage_object_maps(fc) -> None:
    """Stage 'object_maps' once a frame (the passes that test alpha read it too)."""
    if "object_maps" not in fc.shared:
        fc.shared["object_maps"] = True
        fc.stage("object_maps", structs.pack_object_maps(
            [o.material for o in fc.scene.objects], fc.textures))


@dataclass(eq=False)
class TexturePass(Pass):
    modulate: bool = False  # 'color' holds a colour on entry that the texel multiplies
    with_maps: bool = False  # write 'gb_maps'

    def prepare(self, fc) -> None:
        stage_object_maps(fc)

    def encode(self, fc) -> None:
        n = fc.n
        color = fc.buf("color", 16 * n)
        maps = fc.buf("gb_maps", 32 * n) if self.with_maps else fc.pool.get("no_maps", 16)
        fc.launch("texture.cl", "texture_surface", (n,), fc.local(n), fc.buf("vis_id"),
                  fc.buf("setup"), fc.buf("tris"), fc.buf("uvs"), fc.buf("object_maps"),
                  fc.buf("tex"), fc.buf("tex_levels"), fc.buf("texels"),
                  np.int32(self.modulate), np.int32(self.with_maps), np.int32(fc.w), color,
                  maps, defines=self.defines)


def texture_pass(scene, settings, modulate: bool, with_maps: bool) -> TexturePass:
    """``modulate``: 'color' already holds vertex or Gouraud colours."""
    textures = structs.distinct_textures([o.material for o in scene.objects])
    texels = sum(t.texel_count for t in textures)
    what = (f"{len(textures)} texture(s), {texels} texels with mip levels; "
            f"{settings.texture_filter}")
    if with_maps:
        what += "; specular and emission maps"
    reads = ("vis_id", "setup", "tris", "uvs", "tex", "tex_levels", "texels")
    return TexturePass("texture", "texture.cl", ("texture_surface",), what,
                       texture_defines(settings), reads=reads + (("color",) if modulate else ()),
                       writes=("color",) + (("gb_maps",) if with_maps else ()),
                       uploads=("object_maps",), modulate=modulate, with_maps=with_maps)
