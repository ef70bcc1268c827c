/* raster_small.cl — small triangles without binning: one work-item per triangle, an atomic
 * minimum of a 64-bit key per covered sample (the size class of CuRast, Schuetz et al. 2026,
 * and of Nanite's compute rasteriser).
 *
 * A TriSetup record whose covered box is under SMALL_SIDE pixels a side is left out of the
 * bin lists (raster.cl, built with the same SMALL_SIDE) and drawn here instead.  Its
 * work-item walks the box with the same exact 64-bit edge functions, top-left rule and depth
 * interpolation as the fine raster (edges.h) and, where a sample is covered, takes
 *     key = (~bits(z_ndc) << 32) | record index
 * into keys[] by atom_min: reversed-Z puts the nearest sample at the largest z_ndc, whose
 * complemented bits are the smallest (non-negative floats order as their bit patterns), and
 * on equal depth the lower index wins -- the fine raster's total order, so the result is
 * the same whatever order the atomics land in.  The stored key is read first and the atomic
 * skipped where it is already nearer.  merge_small then folds the keys into the fine
 * raster's depth and id buffers with the same order, so the two paths give the same bytes
 * (but for a sample at exactly z_ndc = -0.0, which merge writes as +0.0).
 *
 * A depth-only pass (a shadow map) needs no ids, so raster_small_depth skips the keys: after
 * the fine raster, it takes each covered sample's depth into the depth buffer itself by a
 * 32-bit atomic_max on the depth's bits (the order of non-negative floats; an empty
 * sample's -1.0 is a negative int below them), with no clear and no merge.
 *
 * Kernels
 *   clear_keys(keys, n)                       keys[0..n) = ~0 (no sample)
 *   raster_small(tris, ntris, width, keys)    one work-item per record; records that are not
 *                                             small (or are empty) do nothing
 *   raster_small_depth(tris, ntris, width, depth)
 *                                             the same into the fine raster's depth (as int
 *                                             bits), for depth-only passes
 *   merge_small(keys, n, vis_depth, vis_id)   per sample, the nearer of the key and the fine
 *                                             raster's (depth, id)
 * Buffers
 *   tris       TriSetup[ntris]   setup.cl
 *   keys       ulong[W H]        the small triangles' keys, row-major, W = width
 *   depth      int[W H]          in/out: raster_small_depth's view of vis_depth
 *   vis_depth  float[W H]        in/out: the fine raster's depth (-1 where none)
 *   vis_id     uint[W H]         in/out: the fine raster's records (NO_TRIANGLE where none)
 * Defines: SMALL_SIDE (the size class: boxes under it a side, in pixels; default 16),
 * SMALL_READ_FIRST (1, the default: read the stored key or depth and skip the atomic where
 * it is already nearer -- a plain read racing with other work-items' atomics, harmless
 * since keys only fall and depths only rise, but a data race to a checker: clshade builds
 * with 0 under Oclgrind).
 */
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#pragma OPENCL EXTENSION cl_khr_int64_extended_atomics : enable
#include "edges.h"

#ifndef SMALL_SIDE
#define SMALL_SIDE 16
#endif
#ifndef SMALL_READ_FIRST
#define SMALL_READ_FIRST 1
#endif

#define NO_KEY 0xffffffffffffffffUL

__kernel void clear_keys(__global ulong *keys, const uint n)
{
    const uint i = get_global_id(0);
    if (i < n)
        keys[i] = NO_KEY;
}

/* Walk one small record's box: where a sample is covered, its depth takes part in the
 * minimum -- as a 64-bit key into keys[] (depth_only 0), or as the depth's bits into depth[]
 * by a 32-bit atomic_max (depth_only 1: non-negative floats order as their int bits, and
 * -1.0, an empty sample, as a negative int below them all). */
inline void walk_small(const TriSetup t, const int4 bb, const uint id, const int width,
                       volatile __global ulong *keys, volatile __global int *depth,
                       const int depth_only)
{
    const int bw = bb.z - bb.x, bh = bb.w - bb.y;
    const Edges g = edges_at(t, bb.x, bb.y);
    const float inv_area = t.depth.w;
    for (int r = 0; r <= bh; ++r) {
        const long rowy = (long)r * SUBPIXEL_ONE;
        for (int c = 0; c <= bw; ++c) {
            const long colx = (long)c * SUBPIXEL_ONE;
            const long e0 = g.e[0] + g.dx[0] * rowy - g.dy[0] * colx;
            const long e1 = g.e[1] + g.dx[1] * rowy - g.dy[1] * colx;
            const long e2 = g.e[2] + g.dx[2] * rowy - g.dy[2] * colx;
            if (e0 < g.min[0] || e1 < g.min[1] || e2 < g.min[2])
                continue;
            /* as the fine raster: the weight of vertex k is the edge opposite it */
            const float d = ((float)e1 * t.depth.x + (float)e2 * t.depth.y
                             + (float)e0 * t.depth.z) * inv_area;
            if (!(d >= 0.0f))
                continue;
            const uint bits = d == 0.0f ? 0u : as_uint(d);  /* -0.0 as +0.0 */
            const int at = (bb.y + r) * width + bb.x + c;
            if (depth_only) {
#if SMALL_READ_FIRST
                if ((int)bits > depth[at])  /* depths only rise: a stale read never skips */
#endif
                    atomic_max(depth + at, (int)bits);
            } else {
                const ulong key = ((ulong)(~bits) << 32) | (ulong)id;
#if SMALL_READ_FIRST
                if (key < keys[at])  /* keys only fall: a stale read never skips a needed atomic */
#endif
                    atom_min(keys + at, key);
            }
        }
    }
}

/* the box of record id if it is small (else bw < 0: empty, or binned by raster.cl) */
inline int4 small_box(__global const TriSetup *tris, const uint id)
{
    const int4 bb = tris[id].bbox;
    const int bw = bb.z - bb.x, bh = bb.w - bb.y;
    return (bw < 0 || bh < 0 || bw >= SMALL_SIDE || bh >= SMALL_SIDE) ? (int4)(0, 0, -1, -1)
                                                                       : bb;
}

__kernel void raster_small(__global const TriSetup *tris, const uint ntris, const int width,
                           volatile __global ulong *keys)
{
    const uint id = get_global_id(0);
    if (id >= ntris)
        return;
    const int4 bb = small_box(tris, id);
    if (bb.z < bb.x)
        return;
    walk_small(tris[id], bb, id, width, keys, 0, 0);
}

__kernel void raster_small_depth(__global const TriSetup *tris, const uint ntris,
                                 const int width, volatile __global int *depth)
{
    const uint id = get_global_id(0);
    if (id >= ntris)
        return;
    const int4 bb = small_box(tris, id);
    if (bb.z < bb.x)
        return;
    walk_small(tris[id], bb, id, width, 0, depth, 1);
}

__kernel void merge_small(__global const ulong *keys, const uint n, __global float *vis_depth,
                          __global uint *vis_id)
{
    const uint i = get_global_id(0);
    if (i >= n)
        return;
    const ulong k = keys[i];
    if (k == NO_KEY)
        return;
    const float d = as_float(~(uint)(k >> 32));
    const float fd = vis_depth[i];
    const uint id = (uint)(k & 0xffffffffUL);
    if (d > fd || (d == fd && id < vis_id[i])) {
        vis_depth[i] = d;
        vis_id[i] = id;
    }
}
