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

/* BODY(at, bits) for each covered sample of record t's box bb: at its index in a row-major
 * buffer of rows `width` long, bits its depth's bits (-0.0 as +0.0) */
#define WALK_SMALL(t, bb, width, BODY)                                                     \
    do {                                                                                   \
        const int bw_ = (bb).z - (bb).x, bh_ = (bb).w - (bb).y;                             \
        const Edges g_ = edges_at((t), (bb).x, (bb).y);                                     \
        const float inv_area_ = (t).depth.w;                                               \
        for (int r_ = 0; r_ <= bh_; ++r_) {                                                \
            const long rowy_ = (long)r_ * SUBPIXEL_ONE;                                    \
            for (int c_ = 0; c_ <= bw_; ++c_) {                                            \
                const long colx_ = (long)c_ * SUBPIXEL_ONE;                                \
                const long e0_ = g_.e[0] + g_.dx[0] * rowy_ - g_.dy[0] * colx_;            \
                const long e1_ = g_.e[1] + g_.dx[1] * rowy_ - g_.dy[1] * colx_;            \
                const long e2_ = g_.e[2] + g_.dx[2] * rowy_ - g_.dy[2] * colx_;            \
                if (e0_ < g_.min[0] || e1_ < g_.min[1] || e2_ < g_.min[2])                 \
                    continue;                                                              \
                /* as the fine raster: the weight of vertex k is the edge opposite it */   \
                const float d_ = ((float)e1_ * (t).depth.x + (float)e2_ * (t).depth.y      \
                                  + (float)e0_ * (t).depth.z) * inv_area_;                 \
                if (!(d_ >= 0.0f))                                                         \
                    continue;                                                              \
                const uint bits = d_ == 0.0f ? 0u : as_uint(d_);                           \
                const int at = ((bb).y + r_) * (width) + (bb).x + c_;                      \
                BODY                                                                       \
            }                                                                              \
        }                                                                                  \
    } while (0)

inline void walk_small_depth(const TriSetup t, const int4 bb, const int width,
                             volatile __global int *depth)
{
    /* (depths only rise: a stale read never skips a needed atomic) */
    WALK_SMALL(t, bb, width, {
        if (SMALL_NEEDED((int)bits > depth[at]))
            atomic_max(depth + at, (int)bits);
    });
}

#if SMALL_KEYS
inline void walk_small_keys(const TriSetup t, const int4 bb, const uint id, const int width,
                            volatile __global ulong *keys)
{
    /* (keys only fall: a stale read never skips a needed atomic) */
    WALK_SMALL(t, bb, width, {
        const ulong key = ((ulong)(~bits) << 32) | (ulong)id;
        if (SMALL_NEEDED(key < keys[at]))
            atom_min(keys + at, key);
    });
}
#endif

#endif
