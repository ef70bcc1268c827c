/* gbuffer.cl — from the visibility buffer to the G-buffer, one work-item per sample.
 *
 * What it stores per sample is surface.h's visible_surface().
 *
 * Kernel build_gbuffer(vis_id, tris, src_tris, eye_pos, eye_nrm, vcolor, color_mode, width,
 *                     gb_depth, gb_normal, gb_pos, gb_obj, gb_tri, gb_color)
 *   vis_id      uint[N]       fine raster output (raster.cl)
 *   tris        TriSetup[]    setup.cl
 *   src_tris    uint4[T]      source triangles: vertex indices and object index
 *   eye_pos     float4[V]     vertex.cl
 *   eye_nrm     float4[V]     vertex.cl
 *   vcolor      float4[]      per-vertex colours (color_mode 1) or per-source-triangle colours
 *                             (color_mode 2); unread when color_mode is 0
 *   color_mode  int           0: none, 1: interpolate vcolor per vertex (Gouraud),
 *                             2: vcolor per source triangle (flat)
 *   width       int           samples per row; N = width * height
 *   gb_depth    float[N]      out: z_ndc, reversed (1 near, 0 far); 0 where no surface
 *   gb_normal   float4[N]     out: unit eye-space shading normal, facing the viewer on
 *                             back faces (two-sided lighting); w = 0
 *   gb_pos      float4[N]     out: eye-space position, w = 1; all 0 where no surface
 *   gb_obj      int[N]        out: object index, NO_OBJECT where no surface
 *   gb_tri      int[N]        out: source triangle index, -1 where no surface
 *   gb_color    float4[N]     out: colour from vcolor (color_mode 1, 2), else untouched
 * Defines: PREFETCH_AHEAD (surface.h; 0 by default: CPUs' caches asked ahead).
 */
#include "surface.h"

/* color_mode values. */
#define COLOR_NONE 0
#define COLOR_PER_VERTEX 1
#define COLOR_PER_FACE 2

__kernel void build_gbuffer(__global const uint *vis_id, __global const TriSetup *tris,
                            __global const uint4 *src_tris, __global const float4 *eye_pos,
                            __global const float4 *eye_nrm, __global const float4 *vcolor,
                            const int color_mode, const int width,
                            __global float *gb_depth, __global float4 *gb_normal,
                            __global float4 *gb_pos, __global int *gb_obj,
                            __global int *gb_tri, __global float4 *gb_color)
{
    const int i = get_global_id(0);
    PREFETCH_SURFACES(vis_id, tris, src_tris, eye_pos, eye_nrm, i);
    const uint id = vis_id[i];
    if (id == NO_TRIANGLE) {
        gb_depth[i] = 0.0f;
        gb_normal[i] = (float4)(0.0f);
        gb_pos[i] = (float4)(0.0f);
        gb_obj[i] = NO_OBJECT;
        gb_tri[i] = -1;
        return;
    }
    const Surface v = visible_surface(tris[id], src_tris, eye_pos, eye_nrm, i % width,
                                      i / width);
    const uint4 s = v.src;
    const float3 b = v.b;
    gb_depth[i] = v.depth;
    gb_normal[i] = (float4)(v.normal, 0.0f);
    gb_pos[i] = (float4)(v.pos, 1.0f);
    gb_obj[i] = (int)s.w;
    gb_tri[i] = v.tri;
    if (color_mode == COLOR_PER_VERTEX)
        gb_color[i] = b.x * vcolor[s.x] + b.y * vcolor[s.y] + b.z * vcolor[s.z];
    else if (color_mode == COLOR_PER_FACE)
        gb_color[i] = vcolor[v.tri];
}
