/* small.h — the walk of one small triangle's box by atomics: raster_small.cl's kernels and
 * setup.cl's count_walk_small.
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
 * SMALL_KEYS (0, the default: walk_small_depth alone); SMALL_ROWS_32 (1: in 32-bit
 * integers where a box's edge functions fit; 0, the default: in 64 bits).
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
/* 1: the walk in 32-bit integers where a box's edge functions fit (for devices whose 64-bit
 * integer arithmetic and conversions to float take several instructions each); 0, the
 * default: in 64 bits always (on x86 the 64-bit scalar walk measured faster) */
#ifndef SMALL_ROWS_32
#define SMALL_ROWS_32 0
#endif
/* whether a sample's atomic is needed: where the stored value is not already nearer */
#if SMALL_READ_FIRST
#define SMALL_NEEDED(cond) (cond)
#else
#define SMALL_NEEDED(cond) 1
#endif

/* One covered sample's depth into the minimum (walk_small's body, for either width of E):
 * the weights of the vertices are the edges opposite them, as in the fine raster. */
#if SMALL_KEYS
#define SMALL_SAMPLE_KEY(bits, at)                                                           \
    else {                                                                                   \
        /* keys only fall: a stale read never skips a needed atomic */                       \
        const ulong key = ((ulong)(~(bits)) << 32) | (ulong)id;                              \
        if (SMALL_NEEDED(key < keys[at]))                                                    \
            atom_min(keys + (at), key);                                                      \
    }
#else
#define SMALL_SAMPLE_KEY(bits, at)
#endif
#define SMALL_SAMPLE(ST, r, c)                                                               \
    do {                                                                                     \
        const ST rowy = (ST)(r) * SUBPIXEL_ONE, colx = (ST)(c) * SUBPIXEL_ONE;               \
        const ST e0 = (ST)g.e[0] + (ST)g.dx[0] * rowy - (ST)g.dy[0] * colx;                  \
        const ST e1 = (ST)g.e[1] + (ST)g.dx[1] * rowy - (ST)g.dy[1] * colx;                  \
        const ST e2 = (ST)g.e[2] + (ST)g.dx[2] * rowy - (ST)g.dy[2] * colx;                  \
        if (e0 < (ST)g.min[0] || e1 < (ST)g.min[1] || e2 < (ST)g.min[2])                     \
            break;                                                                           \
        const float d = ((float)e1 * t.depth.x + (float)e2 * t.depth.y                       \
                         + (float)e0 * t.depth.z) * inv_area;                                \
        if (!(d >= 0.0f))                                                                    \
            break;                                                                           \
        const uint bits = d == 0.0f ? 0u : as_uint(d);  /* -0.0 as +0.0 */                   \
        const int at = (bb.y + (r)) * width + bb.x + (c);                                    \
        if (depth_only) {                                                                    \
            /* depths only rise: a stale read never skips a needed atomic */                 \
            if (SMALL_NEEDED((int)bits > depth[at]))                                         \
                atomic_max(depth + at, (int)bits);                                           \
        }                                                                                    \
        SMALL_SAMPLE_KEY(bits, at)                                                           \
    } while (0)

/* Walk one small record's box: where a sample is covered, its depth takes part in the
 * minimum -- as a 64-bit key into keys[] (depth_only 0; SMALL_KEYS 1 only), or as the
 * depth's bits into depth[] by a 32-bit atomic_max (depth_only 1).  With SMALL_ROWS_32 1
 * in 32-bit integers where the box's edge functions fit (edges_fit_32),
 * else in 64 bits: the same bits either way. */
inline void walk_small(const TriSetup t, const int4 bb, const uint id, const int width,
                       volatile __global ulong *keys, volatile __global int *depth,
                       const int depth_only)
{
    const int bw = bb.z - bb.x, bh = bb.w - bb.y;
    const Edges g = edges_at(t, bb.x, bb.y);
    const float inv_area = t.depth.w;
    /* (a box clamped to the screen may belong to a triangle reaching far into the guard
     * band, whose edges do not fit: walked in 64 bits) */
    if (SMALL_ROWS_32 && edges_fit_32(g, (ulong)i_max(bw, bh) * SUBPIXEL_ONE)) {
        for (int r = 0; r <= bh; ++r)
            for (int c = 0; c <= bw; ++c)
                SMALL_SAMPLE(int, r, c);
        return;
    }
    for (int r = 0; r <= bh; ++r)
        for (int c = 0; c <= bw; ++c)
            SMALL_SAMPLE(long, r, c);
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
