/* small.h — the walk of one small triangle's box by atomics: raster_small.cl's kernels and
 * setup.cl's raster_small_source.
 *
 * Where a sample of the box is covered, its depth takes part in a minimum: as a 64-bit key
 * into keys[] (walk_small_keys, which needs the cl_khr_int64 atomics: defined where the
 * includer sets SMALL_KEYS 1), or as the depth's bits into depth[] by a 32-bit atomic_max
 * (walk_small_depth: non-negative floats order as their int bits, and -1.0, an empty
 * sample, as a negative int below them all).  The same exact 64-bit edge functions,
 * top-left rule and depth interpolation as the fine raster (edges.h); built with
 * contraction on, as raster.cl is, for the same bits.
 *
 * Defines: SMALL_READ_FIRST (1, the default: read the stored key or depth and skip the atomic
 * where it is already nearer; 0 under Oclgrind, to whose checker that read is a race);
 * SMALL_KEYS (0, the default: walk_small_depth alone).
 */
#ifndef CLSHADE_SMALL_H
#define CLSHADE_SMALL_H
#include "edges.h"

#ifndef SMALL_READ_FIRST
#define SMALL_READ_FIRST 1
#endif
#ifndef SMALL_KEYS
#define SMALL_KEYS 0
#endif
/* whether a sample's atomic is needed: where the stored value is not already nearer */
#if SMALL_READ_FIRST
#define SMALL_NEEDED(cond) (cond)
#else
#define SMALL_NEEDED(cond) 1
#endif

/* Walk one small record's box: where a sample is covered, its depth takes part in the
 * minimum -- as a 64-bit key into keys[] (depth_only 0; SMALL_KEYS 1 only), or as the
 * depth's bits into depth[] by a 32-bit atomic_max (depth_only 1). */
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
                /* depths only rise: a stale read never skips a needed atomic */
                if (SMALL_NEEDED((int)bits > depth[at]))
                    atomic_max(depth + at, (int)bits);
            }
#if SMALL_KEYS
            else {
                /* keys only fall: a stale read never skips a needed atomic */
                const ulong key = ((ulong)(~bits) << 32) | (ulong)id;
                if (SMALL_NEEDED(key < keys[at]))
                    atom_min(keys + at, key);
            }
#endif
        }
    }
}

inline void walk_small_depth(const TriSetup t, const int4 bb, const int width,
                             volatile __global int *depth)
{
    walk_small(t, bb, 0u, width, 0, depth, 1);
}

#if SMALL_KEYS
inline void walk_small_keys(const TriSetup t, const int4 bb, const uint id, const int width,
                            volatile __global ulong *keys)
{
    walk_small(t, bb, id, width, keys, 0, 0);
}
#endif

#endif
