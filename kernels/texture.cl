/* texture.cl — the fragment processor's texture stage: each sample's texture coordinates,
 * interpolated perspective-correctly, looked up in its object's maps (texture.h).
 *
 * For the triangle the fine raster kept at a sample, the source triangle's per-vertex (u, v)
 * are interpolated with the perspective-correct barycentric coordinates of edges.h's
 * surface_point at the sample's centre, and at the centres one sample to the right and one
 * down (the same triangle's planes, extrapolated past its edges where need be; bary_deltas):
 * their differences are the derivatives that choose the level of detail, exact for the
 * triangle rather than shared by a 2x2 quad.  Then uv * ObjectMaps.uv.xy + ObjectMaps.uv.zw is looked up in each map.
 *
 * Kernel texture_surface(vis_id, tris, src_tris, uvs, object_maps, tex, levels, texels,
 *                        modulate, with_maps, width, color, maps_out)
 *   vis_id       uint[N]        fine raster output (raster.cl)
 *   tris         TriSetup[]     setup.cl;   src_tris  uint4[T]  vertex indices, object
 *   uvs          float2[V]      texture coordinates per vertex
 *   object_maps  ObjectMaps[objects]   texture.h
 *   tex, levels, texels          the packed textures (texture.h)
 *   modulate     int            1: color holds a colour on entry (a vertex colour, or the
 *                               Gouraud colour) that the base texel multiplies; 0: color is
 *                               overwritten with the texel (white where no base map)
 *   with_maps    int            1: write maps_out; 0: leave it unread and unwritten
 *   width        int            samples per row; N = width * height
 *   color        float4[N]      in/out: rgb the base texel (times the colour on entry), a = 1;
 *                               untouched where no surface
 *   maps_out     float4[2N]     out: [2i] the specular map's texel, [2i + 1] the emission
 *                               map's (white where an object has none)
 * Defines: TEXTURE_FILTER, TEXTURE_ANISO (texture.h).
 */
#include "surface.h"
#include "texture.h"

/* The source barycentrics at sample (x, y) (exactly surface_point's) and at (x + 1, y) and
 * (x, y + 1): there the screen-space weights are the centre's plus their per-sample steps
 * (-dy and dx of the opposite edge, times the inverse area), so the 64-bit edge functions
 * are evaluated once; edges.h's source_bary corrects each for perspective. */
typedef struct {
    float3 b, bx, by;
} BaryDeltas;

inline BaryDeltas bary_deltas(const TriSetup t, const int x, const int y)
{
    const Edges g = edges_at(t, x, y);
    const float inv_area = t.depth.w;
    const float l0 = (float)g.e[1] * inv_area, l1 = (float)g.e[2] * inv_area,
                l2 = (float)g.e[0] * inv_area;
    const float s = (float)SUBPIXEL_ONE * inv_area;
    BaryDeltas d;
    d.b = source_bary(t, l0, l1, l2);
    d.bx = source_bary(t, l0 - (float)g.dy[1] * s, l1 - (float)g.dy[2] * s,
                       l2 - (float)g.dy[0] * s);
    d.by = source_bary(t, l0 + (float)g.dx[1] * s, l1 + (float)g.dx[2] * s,
                       l2 + (float)g.dx[0] * s);
    return d;
}

/* (u, v) at barycentrics b of source triangle s (a macro: no pointer is passed) */
#define UV_B(b, s, uvs) ((b).x * (uvs)[(s).x] + (b).y * (uvs)[(s).y] + (b).z * (uvs)[(s).z])

/* a derivative that is finite, or one so large that the coarsest level is taken */
inline float2 finite_step(const float2 d)
{
    return (isfinite(d.x) && isfinite(d.y)) ? d : (float2)(1e30f, 1e30f);
}

__kernel void texture_surface(__global const uint *vis_id, __global const TriSetup *tris,
                              __global const uint4 *src_tris, __global const float2 *uvs,
                              __global const ObjectMaps *object_maps,
                              __global const int4 *tex, __global const int4 *levels,
                              __global const float4 *texels, const int modulate,
                              const int with_maps, const int width,
                              __global float4 *color, __global float4 *maps_out)
{
    const int i = get_global_id(0);
    const uint id = vis_id[i];
    if (id == NO_TRIANGLE)
        return;
    const TriSetup t = tris[id];
    const uint4 s = src_tris[t.xy2f.z];
    const ObjectMaps om = object_maps[s.w];
    float4 base = (float4)(1.0f), spec = (float4)(1.0f), emit = (float4)(1.0f);
    if (om.maps.x >= 0 || om.maps.y >= 0 || om.maps.z >= 0) {
        const BaryDeltas d = bary_deltas(t, i % width, i / width);
        const float2 uv = UV_B(d.b, s, uvs);
        const float2 dx = finite_step(UV_B(d.bx, s, uvs) - uv) * om.uv.xy;
        const float2 dy = finite_step(UV_B(d.by, s, uvs) - uv) * om.uv.xy;
        const float2 at = uv * om.uv.xy + om.uv.zw;
        const int2 wrap = om.sampler.xy;
        if (om.maps.x >= 0)
            base = sample_texture(tex, levels, texels, om.maps.x, at, dx, dy, wrap);
        if (om.maps.y >= 0)
            spec = sample_texture(tex, levels, texels, om.maps.y, at, dx, dy, wrap);
        if (om.maps.z >= 0)
            emit = sample_texture(tex, levels, texels, om.maps.z, at, dx, dy, wrap);
    }
    const float4 c = (float4)(base.xyz, 1.0f);
    color[i] = modulate ? color[i] * c : c;
    if (with_maps) {
        maps_out[2 * i] = spec;
        maps_out[2 * i + 1] = emit;
    }
}
