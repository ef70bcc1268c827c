"""The buffers passes exchange, by name: what each holds (element type, one per what).

Passes declare these names in ``reads`` and ``writes``; a pass touching a frame buffer it did
not declare fails (FrameContext.buf), so the declarations are what the code does.
Rasteriser-internal buffers (counts, offsets, bin lists) belong to the Rasterizer and are
not listed.
"""

from __future__ import annotations

#: resources the renderer provides before any pass runs
INPUTS = {
    "positions": "float4 per vertex: object-space positions of the concatenated meshes",
    "normals": "float4 per vertex: object-space normals",
    "vertex_obj": "uint per vertex: its object",
    "tris": "uint4 per triangle: three vertex indices and the object",
    "caster_tris": "uint4 per shadow-casting triangle",
    "vertex_colors": "float4 per vertex: linear RGB that tints the material (1 where none)",
    "face_colors": "float4 per triangle: the mean of its vertices' colours",
    "uvs": "float2 per vertex: texture coordinates (0 where a mesh has none)",
    "tex": "int4 per texture: its first mip-level record and level count (texture.h)",
    "tex_levels": "int4 per mip level: first texel, width, height",
    "texels": "float4 per texel: linear RGBA of every texture's levels",
}

#: resources passes write
PRODUCED = {
    "xforms": "ObjectXform per object: model-view and normal matrices",
    "projection": "Mat4: the camera's projection",
    "eye_pos": "float4 per vertex: eye-space position",
    "eye_nrm": "float4 per vertex: eye-space normal",
    "clip": "float4 per vertex: clip-space position",
    "setup": "TriSetup per visible triangle: snapped edges, depth and 1/w planes",
    "tile_lists": "per tile: offsets, counts and the triangle indices binned into it",
    "vis_depth": "float per sample: the nearest depth (reversed-Z)",
    "vis_id": "uint per sample: the visible TriSetup record (NO_TRIANGLE where none)",
    "shadow_faces": "ShadowFace per shadow-map face: eye to light clip space, map place",
    "shadow_atlas": "float per texel: every shadow map's depth, face after face",
    "lights": "Light per emitting light, in eye space",
    "materials": "Material per object",
    "object_maps": "ObjectMaps per object: its texture maps, wrap, uv transform, alpha mask",
    "gb_maps": "float4[2] per sample: the specular and emission maps' texels",
    "vcolor": "float4 per vertex (Gouraud) or per triangle (flat): lit colour",
    "gb_depth": "float per sample: z_ndc, 0 where empty",
    "gb_normal": "float4 per sample: unit eye-space normal",
    "gb_pos": "float4 per sample: eye-space position",
    "gb_obj": "int per sample: object index, -1 where empty",
    "gb_tri": "int per sample: source triangle index, -1 where empty",
    "color": "float4 per sample: the lit colour (before shading: the colour that tints the "
             "material, from vertex colours and the base-colour texture)",
    "reproject": "Mat4[2]: frame clip space to clip space at the exposure's ends",
    "motions": "ObjectMotion per object: clip matrices at the exposure's ends",
    "gb_vel": "float2 per sample: screen motion over the exposure, in samples",
    "neighbor_max": "float2 per blur tile: the largest velocity around it",
    "blurred": "float4 per sample: the colour after motion blur",
    "out_f": "float3 per pixel: the resolved linear (or sRGB) image",
    "out_u8": "uchar3 per pixel: the 8-bit image",
}

RESOURCES = {**INPUTS, **PRODUCED}

#: what a caller can ask a frame for, and the resources each needs
OUTPUTS = {
    "image": ("out_u8",),
    "linear": ("out_f",),
    "gbuffer": ("gb_depth", "gb_normal", "gb_pos", "gb_obj", "gb_tri", "color"),
    "velocity": ("gb_vel",),
    "shadow_maps": (),  # the maps the frame renders anyway: nothing added for them
}
