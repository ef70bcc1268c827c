/* velocity.cl — per-sample screen-space motion over a frame's exposure.
 *
 * The frame's geometry is rasterised at the middle of the exposure.  Each vertex is also
 * taken to clip space as it was at the start and as it is at the end of the exposure (its
 * object's model matrix and the camera at those times), and each visible sample interpolates
 * both with the perspective-correct barycentrics of the triangle it shows.  The velocity is
 * the difference of the two screen positions: how far, in samples, that surface point moves
 * while the shutter is open (+x right, +y down).  Samples with no surface get the camera's
 * motion of the far plane along their ray.
 *
 * Kernel motion_vertices(positions, vertex_obj, motions, clip_start, clip_end, count)
 *   positions   float4[V]        model-space positions (w ignored)
 *   vertex_obj  uint[V]          object index of each vertex
 *   motions     ObjectMotion[]   per object: model -> clip at the start and end (clshade.h)
 *   clip_start  float4[V]        out: clip position at the start of the exposure
 *   clip_end    float4[V]        out: ... at its end
 *   count       uint             V
 *
 * Kernel build_velocity(vis_id, tris, src_tris, clip_start, clip_end, reproject, width, height,
 *                      vmax, gb_vel), one work-item per sample
 *   vis_id      uint[N]          fine raster output (raster.cl)
 *   tris        TriSetup[]       setup.cl
 *   src_tris    uint4[T]         source triangles: vertex indices and object index
 *   clip_start, clip_end         motion_vertices
 *   reproject   Mat4[2]          [0] the frame's clip space -> clip space at the
 *                                start (the thesis's M_prev * M^-1), [1] ... at the end; for
 *                                samples with no surface
 *   width, height  int           sample grid; N = width * height
 *   vmax        float            lengths are clamped to vmax samples
 *   gb_vel      float2[N]        out: displacement over the exposure, in samples
 * A point behind the camera at either end (w <= 0) has no screen position there: its w is
 * clamped to a small positive value and the result clamped to vmax, so every value is finite.
 * Defines: none.
 */
#include "edges.h"

__kernel void motion_vertices(__global const float4 *positions, __global const uint *vertex_obj,
                              __global const ObjectMotion *motions,
                              __global float4 *clip_start, __global float4 *clip_end,
                              const uint count)
{
    const uint i = get_global_id(0);
    if (i >= count)
        return;
    const ObjectMotion m = motions[vertex_obj[i]];
    const float4 p = (float4)(positions[i].xyz, 1.0f);
    clip_start[i] = mat4_mul(m.clip_start, p);
    clip_end[i] = mat4_mul(m.clip_end, p);
}

__kernel void build_velocity(__global const uint *vis_id, __global const TriSetup *tris,
                             __global const uint4 *src_tris,
                             __global const float4 *clip_start, __global const float4 *clip_end,
                             __global const Mat4 *reproject,
                             const int width, const int height, const float vmax,
                             __global float2 *gb_vel)
{
    const int i = get_global_id(0);
    const int x = i % width, y = i / width;
    const uint id = vis_id[i];
    /* excerpt: velocity-sample */
    float4 cs, ce;
    if (id == NO_TRIANGLE) {
        /* the far plane (reversed z = 0) along this sample's ray */
        const float4 h = (float4)(((float)x + 0.5f) / (float)width * 2.0f - 1.0f,
                                  1.0f - ((float)y + 0.5f) / (float)height * 2.0f, 0.0f, 1.0f);
        cs = mat4_mul(reproject[0], h);
        ce = mat4_mul(reproject[1], h);
    } else {
        const TriSetup t = tris[id];
        const float3 b = surface_point(t, x, y).b;
        const uint4 s = src_tris[t.xy2f.z];
        cs = b.x * clip_start[s.x] + b.y * clip_start[s.y] + b.z * clip_start[s.z];
        ce = b.x * clip_end[s.x] + b.y * clip_end[s.y] + b.z * clip_end[s.z];
    }
    gb_vel[i] = clamp_length(clip_to_samples(ce, width, height)
                             - clip_to_samples(cs, width, height), vmax);
    /* end excerpt */
}
