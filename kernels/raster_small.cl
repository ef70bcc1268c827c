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
 *   raster_small(tris, sides, ntris, width, keys)
 *                                             one work-item per record; records that are not
 *                                             small (or are empty) do nothing
 *   raster_small_depth(tris, sides, ntris, width, depth, depth_base)
 *                                             the same into the fine raster's depth (as int
 *                                             bits), for depth-only passes
 *   merge_small(keys, n, vis_depth, depth_base, vis_id)
 *                                             per sample, the nearer of the key and the fine
 *                                             raster's (depth from vis_depth[depth_base], id);
 *                                             the key cleared to ~0 as it is read, so keys[0..n)
 *                                             is clear again for the next pass
 * Buffers
 *   tris       TriSetup[ntris]   setup.cl
 *   sides      uchar[ntris]      setup.cl: each record's longer box side (0: empty); a
 *                                record is small where it is 1 .. SMALL_SIDE
 *   keys       ulong[W H]        the small triangles' keys, row-major, W = width; ~0 where
 *                                none (clear on entry to raster_small, clear again after
 *                                merge_small)
 *   depth      int[]             in/out: raster_small_depth's view of vis_depth, the map's
 *                                W x H samples from depth[depth_base] on (a shadow map's place
 *                                in the atlas; 0 for a pass's own buffer)
 *   vis_depth  float[]           in/out: the fine raster's depth (-1 where none), the W x H
 *                                samples from vis_depth[depth_base] on, as depth's
 *   vis_id     uint[W H]         in/out: the fine raster's records (NO_TRIANGLE where none)
 * Defines: SMALL_SIDE (the size class: boxes under it a side, in pixels; default 16),
 * SMALL_READ_FIRST (1, the default: read the stored key or depth and skip the atomic where
 * it is already nearer -- a plain read racing with other work-items' atomics, harmless
 * since keys only fall and depths only rise, but a data race to a checker: clshade builds
 * with 0 under Oclgrind).
 */
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#pragma OPENCL EXTENSION cl_khr_int64_extended_atomics : enable
#define SMALL_KEYS 1
#include "small.h"

#ifndef SMALL_SIDE
#define SMALL_SIDE 16
#endif

#define NO_KEY 0xffffffffffffffffUL

__kernel void clear_keys(__global ulong *keys, const uint n)
{
    const uint i = get_global_id(0);
    if (i < n)
        keys[i] = NO_KEY;
}

/* whether record id is small (its box under SMALL_SIDE a side; not empty, not binned by
 * raster.cl), from its sides[] byte alone */
inline bool is_small(__global const uchar *sides, const uint id)
{
    const uint side = sides[id];
    return side > 0 && side <= SMALL_SIDE;
}

__kernel void raster_small(__global const TriSetup *tris, __global const uchar *sides,
                           const uint ntris, const int width, volatile __global ulong *keys)
{
    const uint id = get_global_id(0);
    if (id >= ntris || !is_small(sides, id))
        return;
    const TriSetup t = tris[id];
    walk_small_keys(t, t.bbox, id, width, keys);
}

__kernel void raster_small_depth(__global const TriSetup *tris, __global const uchar *sides,
                                 const uint ntris, const int width,
                                 volatile __global int *depth, const uint depth_base)
{
    depth += depth_base;
    const uint id = get_global_id(0);
    if (id >= ntris || !is_small(sides, id))
        return;
    const TriSetup t = tris[id];
    walk_small_depth(t, t.bbox, width, depth);
}

__kernel void merge_small(__global ulong *keys, const uint n, __global float *vis_depth,
                          const uint depth_base, __global uint *vis_id)
{
    vis_depth += depth_base;
    const uint i = get_global_id(0);
    if (i >= n)
        return;
    const ulong k = keys[i];
    if (k == NO_KEY)
        return;
    keys[i] = NO_KEY;  /* cleared as read: the next pass's keys need no clear_keys */
    const float d = as_float(~(uint)(k >> 32));
    const float fd = vis_depth[i];
    const uint id = (uint)(k & 0xffffffffUL);
    if (d > fd || (d == fd && id < vis_id[i])) {
        vis_depth[i] = d;
        vis_id[i] = id;
    }
}
