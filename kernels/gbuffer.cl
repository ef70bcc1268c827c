/* gbuffer.cl — from the visibility buffer to the G-buffer, one work-item per sample.
 *
 * For the triangle the fine raster kept at each sample, recompute its exact edge functions at
 * the sample centre, turn them into perspective-correct barycentric coordinates (weights
 * lambda_k / w_k, renormalised), map those into the source triangle (clipping made new
 * vertices; TriSetup.bary* say where they lie in it) and interpolate the eye-space position
 * and normal of the source vertices, as a GLSL varying would be.
 *
 * Kernel build_gbuffer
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
 * A zero-length interpolated normal (or a NaN one) falls back to the face normal.
 * Defines: none.
 */
#include "edges.h"

__kernel void build_gbuffer(__global const uint *vis_id, __global const TriSetup *tris,
                            __global const uint4 *src_tris, __global const float4 *eye_pos,
                            __global const float4 *eye_nrm, __global const float4 *vcolor,
                            const int color_mode, const int width,
                            __global float *gb_depth, __global float4 *gb_normal,
                            __global float4 *gb_pos, __global int *gb_obj,
                            __global int *gb_tri, __global float4 *gb_color)
{
    const int i = get_global_id(0);
    const uint id = vis_id[i];
    if (id == NO_TRIANGLE) {
        gb_depth[i] = 0.0f;
        gb_normal[i] = (float4)(0.0f);
        gb_pos[i] = (float4)(0.0f);
        gb_obj[i] = NO_OBJECT;
        gb_tri[i] = -1;
        return;
    }
    const TriSetup t = tris[id];
    const SurfacePoint sp = surface_point(t, i % width, i / width);
    const float depth = sp.depth;
    const float3 b = sp.b;

    const uint4 s = src_tris[t.xy2f.z];
    const float3 e0 = eye_pos[s.x].xyz, e1 = eye_pos[s.y].xyz, e2 = eye_pos[s.z].xyz;
    const float3 pos = b.x * e0 + b.y * e1 + b.z * e2;
    float3 n = b.x * eye_nrm[s.x].xyz + b.y * eye_nrm[s.y].xyz + b.z * eye_nrm[s.z].xyz;
    /* lengths as arithmetic (the builtins may be calls, clshade.h); the builtin's scaled
     * length only where the squares leave float's range */
    float3 fn = cross3(e1 - e0, e2 - e0);
    float fl = length3(fn);
    if (!(fl > 1e-18f && fl < 1e18f))
        fl = length(fn);
    fn = (fl > 0.0f) ? fn / fl : (float3)(0.0f, 0.0f, 1.0f);
    float nl = length3(n);
    if (!(nl > 1e-18f && nl < 1e18f))
        nl = length(n);
    n = (nl > 1e-20f && nl < INFINITY) ? n / nl : fn;
    if (t.xy2f.w & TRI_BACKFACING)
        n = -n;

    gb_depth[i] = depth;
    gb_normal[i] = (float4)(n, 0.0f);
    gb_pos[i] = (float4)(pos, 1.0f);
    gb_obj[i] = (int)s.w;
    gb_tri[i] = t.xy2f.z;
    if (color_mode == 1)
        gb_color[i] = b.x * vcolor[s.x] + b.y * vcolor[s.y] + b.z * vcolor[s.z];
    else if (color_mode == 2)
        gb_color[i] = vcolor[t.xy2f.z];
}
