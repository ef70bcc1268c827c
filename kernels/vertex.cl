/* vertex.cl — the vertex stage: model -> eye -> clip, one work-item per vertex.
 *
 * Kernel transform_vertices(positions, normals, vertex_obj, xforms, projection, eye_pos, eye_nrm,
 *                          clip, count, time)
 *   positions   float4[V]     model-space positions (w ignored, taken as 1)
 *   normals     float4[V]     model-space normals (w ignored); need not be unit length
 *   vertex_obj  uint[V]       index of the object (into xforms) each vertex belongs to
 *   xforms      ObjectXform[] per-object modelview and normal matrices (clshade.h)
 *   projection  Mat4[1]       the projection, reversed-Z (clshade.h)
 *   eye_pos     float4[V]     out: eye-space position, w = 1
 *   eye_nrm     float4[V]     out: eye-space normal, not normalised (interpolation normalises
 *                             per pixel, as GLSL's varyings are), w = 0
 *   clip        float4[V]     out: clip-space position
 *   count       uint          V
 *   time        float         the scene time of the frame, seconds (for a vertex shader)
 * Defines: USER_VERTEX_SHADER 1: the scene's vertex shader file (docs/shaders.md) is compiled
 * in at the @user marker, and vertex_shader(&position, &normal, time, object) runs on each
 * model-space vertex before the model-view transform.  CLIP_ONLY 1: clip alone is written
 * (eye_pos and eye_nrm are neither read nor written, any buffer will do): the shadow
 * passes, which rasterise positions alone.
 * Follows the fixed pipeline of OpenGL 2.1 (the thesis, part 1): gl_ModelViewMatrix,
 * gl_NormalMatrix, gl_ProjectionMatrix.  Eye-space positions are camera-relative, so world
 * coordinates far from the origin lose no precision here (the modelview is composed in
 * float64 on the host).
 */
#include "clshade.h"

#ifndef CLIP_ONLY
#define CLIP_ONLY 0
#endif

#if USER_VERTEX_SHADER
/* @user: vertex_shader */
#endif

__kernel void transform_vertices(__global const float4 *positions,
                                 __global const float4 *normals,
                                 __global const uint *vertex_obj,
                                 __global const ObjectXform *xforms,
                                 __global const Mat4 *projection,
                                 __global float4 *eye_pos,
                                 __global float4 *eye_nrm,
                                 __global float4 *clip,
                                 const uint count, const float time)
{
    const uint i = get_global_id(0);
    if (i >= count)
        return;
    /* excerpt: vertex-transform */
    const ObjectXform x = xforms[vertex_obj[i]];
    float4 p = (float4)(positions[i].xyz, 1.0f);
    float4 n = (float4)(normals[i].xyz, 0.0f);
#if USER_VERTEX_SHADER
    vertex_shader(&p, &n, time, vertex_obj[i]);
    p.w = 1.0f;
    n.w = 0.0f;
#endif
    const float4 e = mat4_mul(x.modelview, p);
#if !CLIP_ONLY
    eye_pos[i] = (float4)(e.xyz, 1.0f);
    eye_nrm[i] = (float4)(mat4_mul(x.normal, n).xyz, 0.0f);
#endif
    clip[i] = mat4_mul(projection[0], (float4)(e.xyz, 1.0f));
    /* end excerpt */
}
