/* surface.h — the visible surface at one sample, from the visibility buffer: what
 * build_gbuffer (gbuffer.cl) stores and shade_visible (shade.cl) lights on the spot.
 *
 * For the triangle the fine raster kept at the sample, recompute its exact edge functions at
 * the sample centre, turn them into perspective-correct barycentric coordinates (weights
 * lambda_k / w_k, renormalised), map those into the source triangle (clipping made new
 * vertices; TriSetup.bary* say where they lie in it) and interpolate the eye-space position
 * and normal of the source vertices, as a GLSL varying would be.  A zero-length
 * interpolated normal (or a NaN one) falls back to the face normal; on a back face the
 * normal turns to the viewer (two-sided lighting).
 *
 * prefetch_surfaces() asks the caches ahead for the samples PREFETCH_AHEAD work-items on (a
 * define, 0 by default: nothing).  Each sample's surface is a chain of dependent loads (its
 * record, its source triangle, its vertices) that a CPU, running a work-group's work-items
 * one after another, would otherwise wait on in turn; the prefetches walk the chain a link
 * per distance (the record 3 d ahead, the source triangle 2 d, the vertices d), each link
 * read from lines an earlier work-item asked for.  Hints only: the same values either way.
 */
#ifndef CLSHADE_SURFACE_H
#define CLSHADE_SURFACE_H
#include "edges.h"

typedef struct {
    float3 pos;     /* eye-space position */
    float3 normal;  /* unit eye-space shading normal */
    float3 b;       /* barycentric coordinates in the source triangle */
    float depth;    /* z_ndc, reversed */
    uint4 src;      /* the source triangle: vertex indices, object index */
    int tri;        /* source triangle index */
} Surface;

#ifndef PREFETCH_AHEAD
#define PREFETCH_AHEAD 0
#endif

/* clang's prefetch on CPUs: PoCL's prefetch() builtin does nothing.  Elsewhere (GPUs, whose
 * clang front ends take no __global pointer for it), and under Oclgrind
 * (CLSHADE_LIBRARY_MATH: no LLVM intrinsics there), OpenCL's own, which keeps the loads
 * the addresses come from for Oclgrind's bounds checks. */
#if defined(__clang__) && (defined(__x86_64__) || defined(__aarch64__)) && !CLSHADE_LIBRARY_MATH
#define PREFETCH(p) __builtin_prefetch((__global const char *)(p), 0, 3)
#else
#define PREFETCH(p) prefetch((__global const char *)(p), 1)
#endif

/* prefetch_surfaces for work-item i of a launch ending at work-item end (exclusive) */
#if PREFETCH_AHEAD
inline void prefetch_surfaces(__global const uint *vis_id, __global const TriSetup *tris,
                              __global const uint4 *src_tris, __global const float4 *eye_pos,
                              __global const float4 *eye_nrm, const int i, const int end)
{
    const int d = PREFETCH_AHEAD;
    if (i + 3 * d < end) {
        const uint f = vis_id[i + 3 * d];
        if (f != NO_TRIANGLE) {
            PREFETCH(&tris[f]);
            PREFETCH((__global const char *)&tris[f] + 64);  /* its second line */
        }
    }
    if (i + 2 * d < end) {
        const uint f = vis_id[i + 2 * d];
        if (f != NO_TRIANGLE)
            PREFETCH(&src_tris[tris[f].xy2f.z]);
    }
    if (i + d < end) {
        const uint f = vis_id[i + d];
        if (f != NO_TRIANGLE) {
            const uint4 s = src_tris[tris[f].xy2f.z];
            PREFETCH(&eye_pos[s.x]);
            PREFETCH(&eye_pos[s.y]);
            PREFETCH(&eye_pos[s.z]);
            PREFETCH(&eye_nrm[s.x]);
            PREFETCH(&eye_nrm[s.y]);
            PREFETCH(&eye_nrm[s.z]);
        }
    }
}
#define PREFETCH_SURFACES(vis_id, tris, src_tris, eye_pos, eye_nrm, i) \
    prefetch_surfaces(vis_id, tris, src_tris, eye_pos, eye_nrm, i, \
                      (int)(get_global_offset(0) + get_global_size(0)))
#else
#define PREFETCH_SURFACES(vis_id, tris, src_tris, eye_pos, eye_nrm, i)
#endif

CLSHADE_ALWAYS_INLINE Surface visible_surface(const TriSetup t, __global const uint4 *src_tris,
                                              __global const float4 *eye_pos,
                                              __global const float4 *eye_nrm, const int x,
                                              const int y)
{
    const SurfacePoint sp = surface_point(t, x, y);
    const float3 b = sp.b;
    const uint4 s = src_tris[t.xy2f.z];
    const float3 e0 = eye_pos[s.x].xyz, e1 = eye_pos[s.y].xyz, e2 = eye_pos[s.z].xyz;
    float3 n = b.x * eye_nrm[s.x].xyz + b.y * eye_nrm[s.y].xyz + b.z * eye_nrm[s.z].xyz;
    float3 fn = cross3(e1 - e0, e2 - e0);
    const float fl = length3_safe(fn);
    fn = (fl > 0.0f) ? fn / fl : (float3)(0.0f, 0.0f, 1.0f);
    const float nl = length3_safe(n);
    n = (nl > 1e-20f && nl < INFINITY) ? n / nl : fn;
    if (t.xy2f.w & TRI_BACKFACING)
        n = -n;
    Surface o;
    o.pos = b.x * e0 + b.y * e1 + b.z * e2;
    o.normal = n;
    o.b = b;
    o.depth = sp.depth;
    o.src = s;
    o.tri = t.xy2f.z;
    return o;
}

#endif
