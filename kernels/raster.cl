/* raster.cl — binning into 8x8-pixel tiles and the fine raster with its depth test.
 *
 * The stages of cudaraster (Laine & Karras, HPG 2011), reduced: TriSetup records are binned
 * into the screen tiles their edges touch (bin_count, then an exclusive scan of the counts on
 * the host or device, then bin_write); then one work-item per tile walks its list and keeps,
 * per pixel, the nearest triangle.  One work-item per 8x8 tile with each row as an 8-wide
 * vector suits PoCL, which vectorises across the row; TILE_SIZE 4 and 16 are there to be
 * measured (bench/test_workgroups.py).  Below, floatT, uintT, intT and
 * longT are the TILE_SIZE-wide vectors (float8 ... for the default 8).
 *
 * Determinism without ordered lists: the atomics of the binning make the order of a tile's
 * list vary from run to run, so the depth test is a total order, not "first wins": a sample
 * keeps the largest z_ndc (reversed-Z: nearest), and on equal depth the lowest TriSetup
 * index.  The result is the same bytes whatever order the list is in.
 *
 * Kernels
 *   bin_count(tris, sides, ntris, tiles_x, tile_counts, ntiles, wide_tiles, huge_tiles, wide)
 *                                                       atomic count per tile
 *   bin_write(tris, sides, ntris, tiles_x, tile_cursor, tile_tris, wide_tiles)
 *     one work-item per record, walking the tiles of its box.  A record whose box spans more
 *     than wide_tiles tiles is not walked there: bin_count lists it in wide -- in the huge
 *     list (wide[ntris ..]) if it spans more than huge_tiles, else in the wide list
 *     (wide[0 ..]), their lengths counted in tile_counts[ntiles] and tile_counts[ntiles + 1]
 *     (cleared with the tile counts) -- and bin_write skips it.  wide_tiles 0xFFFFFFFF (a
 *     CPU, where each work-item is a loop anyway): none is wide.
 *   bin_count_wide(tris, ntris, tiles_x, tile_counts, ntiles, wide)
 *   bin_write_wide(tris, ntris, tiles_x, tile_counts, ntiles, wide, tile_cursor, tile_tris,
 *                  capacity)
 *     the wide lists' records, 2-D (rows, split), their lengths read on the device (no count
 *     goes to the host).  Of the wide list, work-item (r, k) takes records r, r + rows, ...
 *     and of each the tiles k, k + split, ... of its box (row-major), so a big triangle's
 *     hundreds of tiles spread over `split` work-items while a small one takes one, not
 *     `split`.  The huge list's records (a few screen-filling triangles) have their tiles
 *     spread over all rows x split items, one record after another, so 10^5 tiles take a
 *     few steps each (a lone work-item walking 10^5 tiles takes 100 ms on a GPU).
 *     bin_write_wide writes only the entries that fit tile_tris[0..capacity).
 *   bin_write_capped(tris, sides, ntris, tiles_x, tile_cursor, tile_tris, wide_tiles,
 *                    capacity, tile_counts, ntiles, total, stats, slot)
 *     bin_write writing only the entries that fit tile_tris[0..capacity): for a host that
 *     sizes the lists from an earlier frame instead of reading the total back.  total[0]
 *     is the device-side scan's sum of tile_counts: stats[slot] = total[0] for the host,
 *     and where the lists did not fit (total[0] > capacity) every count of the ntiles is
 *     cleared, so the fine raster reads no entry that was not written (the host renders
 *     the frame again with more room)
 *   clear_counts(counts, n)                             counts[0..n) = 0 (one per item)
 *   place_map(vis_depth, atlas, offset, n)              atlas[offset + i] = vis_depth[i],
 *     i < n: a shadow map's depth into its place in the atlas (shadow.h), for a map
 *     rendered into a buffer of its own (DeviceProfile.atlas_views off; the fine raster
 *     otherwise writes the map in place, from depth_base).  A kernel, not
 *     clEnqueueCopyBuffer, so that Oclgrind's uninitialised-value check follows the copy.
 *   fine_raster(tris, tile_offsets, tile_counts, tile_tris, tiles_x, width, height,
 *               vis_depth, depth_base, vis_id)
 *     2-D: (tiles, split), split a divisor of TILE_SIZE.  Work-item (t, k) keeps the nearest
 *     triangle of rows k, k + split, ... of tile t: one work-item per tile on a CPU (each row
 *     a TILE_SIZE-wide vector), one per row on a GPU (a 1024^2 shadow map has only 16384
 *     tiles of 8x8, too few work-items to fill one).
 *   fine_raster_masked(tris, tile_offsets, tile_counts, tile_tris, tiles_x, width, height,
 *                      src_tris, uvs, object_maps, tex, levels, texels, vis_depth,
 *                      depth_base, vis_id)
 *     fine_raster with alpha masks: a triangle whose object's ObjectMaps has MAPS_ALPHA_MASK
 *     covers only the samples where its base-colour texture's alpha, bilinear in level 0 at
 *     the sample's perspective-correct (u, v), is at least the cutoff (texture.h), in the
 *     view and in shadow maps alike.  src_tris are the triangles setup read (uint4: vertex
 *     indices, object), uvs float2 per vertex.
 * Buffers
 *   tris          TriSetup[ntris]    setup.cl
 *   sides         uchar[ntris]       setup.cl: each record's longer box side (0: empty), which
 *                                    the bin kernels test before reading the record
 *   tile_counts   uint[tiles + 2]    number of triangles binned into each tile; the wide
 *                                    lists' lengths
 *   tile_cursor   uint[tiles]        starts as the exclusive scan of tile_counts
 *   tile_offsets  uint[tiles]        exclusive scan of tile_counts
 *   tile_tris     uint[sum]          TriSetup indices, grouped by tile
 *   wide          uint[2 ntris]      the wide list, then the huge list
 *   vis_depth     float[]            out (in/out with DEPTH_MERGE): z_ndc of the visible
 *                                    surface, -1 where none, the height x width samples
 *                                    from vis_depth[depth_base] on (a shadow map's place in
 *                                    the atlas; 0 for the view's)
 *   vis_id        uint[height*width]   out: TriSetup index, NO_TRIANGLE where none
 * Tiles are numbered row-major, tiles_x = ceil(width / TILE_SIZE).
 * Defines: TILE_SIZE (4, 8 or 16; default 8, clshade.h); DEPTH_ONLY (1: fine_raster keeps the
 * depth alone and leaves vis_id unwritten, for shadow maps: equal depths are one value, so no
 * tie-break is needed); FINE_ROWS_32 (1, default: the fine raster evaluates a tile's rows
 * in 32-bit lanes where every edge function of the tile fits, 0: always in 64 bits; the same
 * values either way); FINE_F64 (1 on x86 with cl_khr_fp64: 64-bit rows converted to float
 * through doubles, 0: directly; the same floats); SMALL_SIDE (> 0: the bin kernels leave
 * out records whose box is under that many pixels a side (sides[] at most SMALL_SIDE),
 * which raster_small.cl draws; default 0, every non-empty record binned); DEPTH_MERGE (1,
 * with DEPTH_ONLY: the depth holds what setup.cl's count_walk_small drew, and each tile's
 * nearest merges into it; default 0).
 */
#include "edges.h"
#include "texture.h"

#ifndef DEPTH_ONLY
#define DEPTH_ONLY 0
#endif
/* DEPTH_MERGE (with DEPTH_ONLY): the depth holds samples drawn before (setup.cl's
 * count_walk_small, on a depth cleared to -1.0): each tile's nearest depth merges into
 * them, as the small triangles' atomic_max would (DEPTH_MERGED), and a tile with no record
 * is left as it is; 0: every sample written */
#ifndef DEPTH_MERGE
#define DEPTH_MERGE 0
#endif
/* SMALL_SIDE > 0: records whose covered box is under SMALL_SIDE pixels a side are not
 * binned; raster_small.cl draws them (with the same SMALL_SIDE) */
#ifndef SMALL_SIDE
#define SMALL_SIDE 0
#endif
/* Whether the record whose sides[] entry is `side` stays out of the bin lists: empty (0), or
 * small, under SMALL_SIDE pixels a side (setup.cl's box_side: its longer side).  A byte a
 * record, so the bin kernels skip those records without reading them. */
#define NOT_BINNED(side) ((side) == 0 || (SMALL_SIDE > 0 && (side) <= SMALL_SIDE))

#define TVEC_(type, n) type##n
#define TVEC(type, n) TVEC_(type, n)
#define floatT TVEC(float, TILE_SIZE)
#define uintT TVEC(uint, TILE_SIZE)
#define intT TVEC(int, TILE_SIZE)
#define longT TVEC(long, TILE_SIZE)
#define convert_intT TVEC(convert_int, TILE_SIZE)
#define convert_floatT TVEC(convert_float, TILE_SIZE)
#define vstoreT TVEC(vstore, TILE_SIZE)
/* any() and select() of a row as operators, vstore of a whole row as a store with 4-byte
 * alignment (clang) -- not the builtins, which a CPU driver may leave as calls (clshade.h) */
#define ANY_4(m) ((((m).lo | (m).hi).x | ((m).lo | (m).hi).y) != 0)
#define ANY_8(m) ANY_4((m).lo | (m).hi)
#define ANY_16(m) ANY_8((m).lo | (m).hi)
#define ANY_T TVEC(ANY_, TILE_SIZE)
#if defined(__clang__)
typedef floatT floatT_unaligned __attribute__((aligned(4)));
typedef uintT uintT_unaligned __attribute__((aligned(4)));
#define STORE_ROW_F(v, p) (*(__global floatT_unaligned *)(p) = (v))
#define LOAD_ROW_F(p) (*(__global const floatT_unaligned *)(p))
#define STORE_ROW_U(v, p) (*(__global uintT_unaligned *)(p) = (v))
#else
#define STORE_ROW_F(v, p) vstoreT((v), 0, (p))
#define LOAD_ROW_F(p) TVEC(vload, TILE_SIZE)(0, (p))
#define STORE_ROW_U(v, p) vstoreT((v), 0, (p))
#endif
/* The nearer of a tile's depth d and the depth drawn before, p (scalars or rows), as the
 * small triangles' atomic_max on int bits would have it after the fine raster wrote d: the
 * larger, -1.0 (empty) below every depth; of equal depths, p: the atomics write +0.0 for
 * -0.0, so where d is -0.0 and p +0.0, +0.0 (and p is never -0.0).  Without DEPTH_MERGE, d. */
#if DEPTH_MERGE
#define DEPTH_MERGED(d, p) ((d) > (p) ? (d) : (p))
#else
#define DEPTH_MERGED(d, p) (d)
#endif
#if TILE_SIZE == 4
#define TILE_COLUMNS(T) (T)(0, 1, 2, 3)
#elif TILE_SIZE == 8
#define TILE_COLUMNS(T) (T)(0, 1, 2, 3, 4, 5, 6, 7)
#else
#define TILE_COLUMNS(T) (T)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
#endif

/* Whether every edge function of triangle g over the TILE_SIZE^2 samples from its origin fits
 * in 32 bits (|E| + (|dx| + |dy|) (TILE_SIZE - 1) subpixels < 2^31): then the tile's rows are
 * evaluated in 32-bit lanes, the same values as in 64 bits, with 32-bit to float conversions
 * (a CPU without AVX-512 has no vector conversion from 64 bits: one scalar conversion a lane).
 * FINE_ROWS_32 0 keeps every row in 64 bits (tests/test_pipeline.py: the same bytes). */
#ifndef FINE_ROWS_32
#define FINE_ROWS_32 1
#endif
inline bool edges_fit_int(const Edges g)
{
    return FINE_ROWS_32 && edges_fit_32(g, (TILE_SIZE - 1) * SUBPIXEL_ONE);
}

/* A row of 64-bit edge values as floats, rounded to nearest as convert_float does.  On x86
 * (PoCL) through doubles: |E| < 2^51 always (the guard band keeps snapped coordinates under
 * 2^24 subpixels), so adding 1.5 * 2^52's bits as an integer and subtracting it as a double
 * gives E exactly, and the double rounds once to the same float; AVX2 has vector
 * instructions for each step, and none from 64-bit integers to float.  FINE_F64 0: directly. */
/* excerpt: row-cover */
#if !defined(FINE_F64) && defined(__clang__) && defined(__x86_64__) && defined(cl_khr_fp64)
#define FINE_F64 1
#endif
#if FINE_F64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#define doubleT TVEC(double, TILE_SIZE)
#define as_doubleT TVEC(as_double, TILE_SIZE)
#define LONG_TO_FLOAT(e) convert_floatT(as_doubleT((e) + 0x4338000000000000L) - 0x1.8p52)
#else
#define LONG_TO_FLOAT(e) convert_floatT(e)
#endif

/* Row r of a tile for triangle t with edges g, in lanes of type VT (intT or longT) with
 * scalars ST: writes the samples covered (-1 lanes) to `in` and their z_ndc to `d`. */
#define ROW_COVER(VT, ST, cols, r, in, d, TO_FLOAT)                                           \
    do {                                                                                      \
        const ST rowy = (ST)(r) * SUBPIXEL_ONE;                                               \
        const VT e0 = (ST)g.e[0] + (ST)g.dx[0] * rowy - (ST)g.dy[0] * cols;                   \
        const VT e1 = (ST)g.e[1] + (ST)g.dx[1] * rowy - (ST)g.dy[1] * cols;                   \
        const VT e2 = (ST)g.e[2] + (ST)g.dx[2] * rowy - (ST)g.dy[2] * cols;                   \
        in = convert_intT((e0 >= (ST)g.min[0]) & (e1 >= (ST)g.min[1]) & (e2 >= (ST)g.min[2])); \
        /* weight of vertex k is the edge opposite it */                                      \
        d = (TO_FLOAT(e1) * t.depth.x + TO_FLOAT(e2) * t.depth.y                              \
             + TO_FLOAT(e0) * t.depth.z) * inv_area;                                          \
    } while (0)
/* end excerpt */

/* Does the triangle reach any pixel centre of tile (tx, ty)?  Per edge, test the tile's
 * sample that maximises E; if even that one fails, the whole tile is outside. */
inline bool touches_tile(const TriSetup t, const int tx, const int ty)
{
    const int ox = tx * TILE_SIZE, oy = ty * TILE_SIZE;
    const Edges g = edges_at(t, ox, oy);
    const long span = (TILE_SIZE - 1) * SUBPIXEL_ONE;
    for (int k = 0; k < 3; ++k) {
        long best = g.e[k];
        if (-g.dy[k] > 0) best += -g.dy[k] * span;  /* dE/dx = -dy */
        if (g.dx[k] > 0) best += g.dx[k] * span;    /* dE/dy = dx */
        if (best < g.min[k])
            return false;
    }
    return true;
}

/* the number of tiles a pixel range (xmin, ymin, xmax, ymax) touches */
inline int tiles_in(const int4 bb)
{
    return ((bb.z >> TILE_SHIFT) - (bb.x >> TILE_SHIFT) + 1)
           * ((bb.w >> TILE_SHIFT) - (bb.y >> TILE_SHIFT) + 1);
}

/* the k-th, (k + split)-th, ... tile of bounding box bb, calling BODY(tx, ty) */
#define FOR_TILES(bb, k, split, BODY)                                                      \
    do {                                                                                   \
        const int x0_ = (bb).x >> TILE_SHIFT, y0_ = (bb).y >> TILE_SHIFT;                   \
        const int bw_ = ((bb).z >> TILE_SHIFT) - x0_ + 1;                                   \
        const int n_ = tiles_in(bb);                                                       \
        for (int j_ = (k); j_ < n_; j_ += (split)) {                                        \
            const int tx = x0_ + j_ % bw_, ty = y0_ + j_ / bw_;                             \
            BODY                                                                           \
        }                                                                                  \
    } while (0)

__kernel void clear_counts(__global uint *counts, const uint n)
{
    const uint i = get_global_id(0);
    if (i < n)
        counts[i] = 0u;
}

__kernel void place_map(__global const float *vis_depth, __global float *atlas,
                        const uint offset, const uint n)
{
    const uint i = get_global_id(0);
    if (i < n)
        atlas[offset + i] = vis_depth[i];
}

/* Is record bb one for the wide lists (its box over wide_tiles tiles)?  The rest are binned
 * by one work-item each. */
#define IS_WIDE(bb, wide_tiles) ((uint)tiles_in(bb) > (wide_tiles))

/* The wide lists, counted in tile_counts[ntiles] (wide) and tile_counts[ntiles + 1] (huge),
 * cleared with the tile counts: a record of over huge_tiles tiles to the huge list
 * (wide[ntris ..]), else to the wide list (wide[0 ..]). */
inline void list_wide(volatile __global uint *counters, volatile __global uint *wide,
                      const uint i, const int4 bb, const uint ntris, const uint huge_tiles)
{
    if ((uint)tiles_in(bb) > huge_tiles)
        wide[ntris + atomic_inc(&counters[1])] = i;
    else
        wide[atomic_inc(&counters[0])] = i;
}

__kernel void bin_count(__global const TriSetup *tris, __global const uchar *sides,
                        const uint ntris, const int tiles_x,
                        volatile __global uint *tile_counts, const uint ntiles,
                        const uint wide_tiles, const uint huge_tiles,
                        volatile __global uint *wide)
{
    const uint i = get_global_id(0);
    if (i >= ntris || NOT_BINNED(sides[i]))
        return;
    const int4 bb = tris[i].bbox;
    if (IS_WIDE(bb, wide_tiles)) {
        list_wide(tile_counts + ntiles, wide, i, bb, ntris, huge_tiles);
        return;
    }
    const TriSetup t = tris[i];
    FOR_TILES(bb, 0, 1, {
        if (touches_tile(t, tx, ty))
            atomic_inc(&tile_counts[ty * tiles_x + tx]);
    });
}

__kernel void bin_write(__global const TriSetup *tris, __global const uchar *sides,
                        const uint ntris, const int tiles_x,
                        volatile __global uint *tile_cursor, __global uint *tile_tris,
                        const uint wide_tiles)
{
    const uint i = get_global_id(0);
    if (i >= ntris || NOT_BINNED(sides[i]))
        return;
    const int4 bb = tris[i].bbox;
    if (IS_WIDE(bb, wide_tiles))
        return;
    const TriSetup t = tris[i];
    FOR_TILES(bb, 0, 1, {
        if (touches_tile(t, tx, ty))
            tile_tris[atomic_inc(&tile_cursor[ty * tiles_x + tx])] = i;
    });
}

__kernel void bin_write_capped(__global const TriSetup *tris, __global const uchar *sides,
                               const uint ntris, const int tiles_x,
                               volatile __global uint *tile_cursor, __global uint *tile_tris,
                               const uint wide_tiles, const uint capacity,
                               __global uint *tile_counts, const uint ntiles,
                               __global const ulong *total, __global ulong *stats,
                               const uint slot)
{
    const uint i = get_global_id(0);
    const ulong n = total[0];
    if (i == 0)
        stats[slot] = n;
    if (n > capacity)  /* the lists did not fit: the fine raster reads none of them */
        for (uint k = i; k < ntiles; k += get_global_size(0))
            tile_counts[k] = 0u;
    if (i >= ntris || NOT_BINNED(sides[i]))
        return;
    const int4 bb = tris[i].bbox;
    if (IS_WIDE(bb, wide_tiles))
        return;
    const TriSetup t = tris[i];
    FOR_TILES(bb, 0, 1, {
        if (touches_tile(t, tx, ty)) {
            const uint at = atomic_inc(&tile_cursor[ty * tiles_x + tx]);
            if (at < capacity)
                tile_tris[at] = i;
        }
    });
}

/* The wide lists' records in a (rows, split) launch: of the wide list, work-item (r, k)
 * takes records r, r + rows, ... and of each the tiles k, k + split, ...; of the huge list,
 * every record's tiles spread over all the items (item g = r split + k takes the tiles g,
 * g + rows split, ...).  n_wide and n_huge are the lists' lengths. */
#define FOR_WIDE(wide, ntris, n_wide, n_huge, BODY)                                        \
    do {                                                                                   \
        const uint rows_ = get_global_size(0);                                             \
        const int k_ = get_global_id(1), split_ = get_global_size(1);                       \
        for (uint w_ = get_global_id(0); w_ < (n_wide); w_ += rows_)                        \
            WIDE_RECORD((wide)[w_], k_, split_, BODY);                                      \
        const int g_ = (int)get_global_id(0) * split_ + k_, items_ = (int)rows_ * split_;   \
        for (uint h_ = 0; h_ < (n_huge); ++h_)                                              \
            WIDE_RECORD((wide)[(ntris) + h_], g_, items_, BODY);                            \
    } while (0)

/* Record i's tiles first, first + stride, ... (none where first is past them). */
#define WIDE_RECORD(index, first, stride, BODY)                                            \
    do {                                                                                   \
        const uint i = (index);                                                            \
        const int4 bb = tris[i].bbox;                                                      \
        if ((first) < tiles_in(bb)) {                                                      \
            const TriSetup t = tris[i];                                                    \
            FOR_TILES(bb, first, stride, BODY);                                            \
        }                                                                                  \
    } while (0)

__kernel void bin_count_wide(__global const TriSetup *tris, const uint ntris,
                             const int tiles_x, volatile __global uint *tile_counts,
                             const uint ntiles, __global const uint *wide)
{
    const uint n_wide = tile_counts[ntiles], n_huge = tile_counts[ntiles + 1];
    FOR_WIDE(wide, ntris, n_wide, n_huge, {
        if (touches_tile(t, tx, ty))
            atomic_inc(&tile_counts[ty * tiles_x + tx]);
    });
}

__kernel void bin_write_wide(__global const TriSetup *tris, const uint ntris,
                             const int tiles_x, __global const uint *tile_counts,
                             const uint ntiles, __global const uint *wide,
                             volatile __global uint *tile_cursor, __global uint *tile_tris,
                             const uint capacity)
{
    const uint n_wide = tile_counts[ntiles], n_huge = tile_counts[ntiles + 1];
    FOR_WIDE(wide, ntris, n_wide, n_huge, {
        if (touches_tile(t, tx, ty)) {
            const uint at = atomic_inc(&tile_cursor[ty * tiles_x + tx]);
            if (at < capacity)
                tile_tris[at] = i;
        }
    });
}

/* Alpha mask: clear the samples of row r of tile (ox, oy) where triangle t's base-colour
 * alpha (bilinear in level 0, texture.h) is below its object's cutoff. */
inline intT alpha_test_row(const TriSetup t, intT in, const int ox, const int y,
                           const ObjectMaps om, __global const uint4 *src_tris,
                           __global const float2 *uvs, __global const int4 *tex,
                           __global const int4 *levels, __global const float4 *texels)
{
    const uint4 s = src_tris[t.xy2f.z];
    int lanes[TILE_SIZE];
    vstoreT(in, 0, lanes);
    for (int c = 0; c < TILE_SIZE; ++c) {
        if (!lanes[c])
            continue;
        const SurfacePoint sp = surface_point(t, ox + c, y);
        const float2 uv = sp.b.x * uvs[s.x] + sp.b.y * uvs[s.y] + sp.b.z * uvs[s.z];
        const float a = sample_bilinear(levels, texels, tex[om.maps.x].x,
                                        uv * om.uv.xy + om.uv.zw, om.sampler.xy).w;
        if (!(a >= om.alpha.x))
            lanes[c] = 0;
    }
    return TVEC(vload, TILE_SIZE)(0, lanes);
}

/* The fine raster of one work-item's rows of one tile (both kernels below); with ``masked``
 * the samples an alpha mask cuts out are not covered. */
inline void fine_tile(__global const TriSetup *tris, __global const uint *tile_offsets,
                      __global const uint *tile_counts, __global const uint *tile_tris,
                      const int tiles_x, const int width, const int height,
                      __global float *vis_depth, __global uint *vis_id, const int masked,
                      __global const uint4 *src_tris, __global const float2 *uvs,
                      __global const ObjectMaps *object_maps, __global const int4 *tex,
                      __global const int4 *levels, __global const float4 *texels)
{
    const int tile = get_global_id(0);
    const int row0 = get_global_id(1), split = get_global_size(1);
    const int tx = tile % tiles_x, ty = tile / tiles_x;
    const int ox = tx * TILE_SIZE, oy = ty * TILE_SIZE;
    if (oy >= height)
        return;

    floatT best_d[TILE_SIZE];
#if !DEPTH_ONLY
    uintT best_i[TILE_SIZE];
#endif
    for (int r = row0; r < TILE_SIZE; r += split) {
        best_d[r] = (floatT)(-1.0f);
#if !DEPTH_ONLY
        best_i[r] = (uintT)(NO_TRIANGLE);
#endif
    }
    const longT col = TILE_COLUMNS(longT) * SUBPIXEL_ONE;
    const intT col32 = TILE_COLUMNS(intT) * SUBPIXEL_ONE;

    const uint first = tile_offsets[tile], n = tile_counts[tile];
    for (uint k = 0; k < n; ++k) {
        const uint id = tile_tris[first + k];
        const TriSetup t = tris[id];
        const Edges g = edges_at(t, ox, oy);
        const int r1 = t.bbox.w - oy < TILE_SIZE - 1 ? t.bbox.w - oy : TILE_SIZE - 1;
        int r0 = t.bbox.y - oy > 0 ? t.bbox.y - oy : 0;
        if (split > 1)  /* the first of this item's rows at or after r0 */
            r0 += (row0 - r0 % split + split) % split;
        const float inv_area = t.depth.w;
        ObjectMaps om;
        bool cut = false;
        if (masked) {
            om = object_maps[src_tris[t.xy2f.z].w];
            cut = (om.maps.w & MAPS_ALPHA_MASK) != 0;
        }
        /* excerpt: fine-raster-row */
        const bool fit = edges_fit_int(g);  /* every E of this tile within 32 bits */
        for (int r = r0; r <= r1; r += split) {
            intT in;
            floatT d;
            if (fit)
                ROW_COVER(intT, int, col32, r, in, d, convert_floatT);
            else
                ROW_COVER(longT, long, col, r, in, d, LONG_TO_FLOAT);
            if (!ANY_T(in))
                continue;
            if (cut) {
                in = alpha_test_row(t, in, ox, oy + r, om, src_tris, uvs, tex, levels, texels);
                if (!ANY_T(in))
                    continue;
            }
#if DEPTH_ONLY
            best_d[r] = (in & (d >= (floatT)(0.0f)) & (d > best_d[r])) ? d : best_d[r];
#else
            /* (comparisons of vectors give -1 where true: select()'s masks) */
            const intT nearer = (d > best_d[r]) | ((d == best_d[r]) & (best_i[r] > id));
            const intT take = in & (d >= (floatT)(0.0f)) & nearer;
            best_d[r] = take ? d : best_d[r];
            best_i[r] = take ? (uintT)(id) : best_i[r];
#endif
        }
        /* end excerpt */
    }

#if DEPTH_MERGE
    if (n == 0)
        return;  /* only the samples drawn before */
#endif
    if (ox + TILE_SIZE <= width && oy + TILE_SIZE <= height) {  /* a whole tile: rows */
        for (int r = row0; r < TILE_SIZE; r += split) {
#if DEPTH_MERGE
            best_d[r] = DEPTH_MERGED(best_d[r], LOAD_ROW_F(vis_depth + (oy + r) * width + ox));
#endif
            STORE_ROW_F(best_d[r], vis_depth + (oy + r) * width + ox);
#if !DEPTH_ONLY
            STORE_ROW_U(best_i[r], vis_id + (oy + r) * width + ox);
#endif
        }
        return;
    }
    for (int r = row0; r < TILE_SIZE; r += split) {
        const int y = oy + r;
        if (y >= height)
            break;
        float bd[TILE_SIZE];
        vstoreT(best_d[r], 0, bd);
        for (int c = 0; c < TILE_SIZE && ox + c < width; ++c)
            vis_depth[y * width + ox + c] = DEPTH_MERGED(bd[c], vis_depth[y * width + ox + c]);
#if !DEPTH_ONLY
        uint bi[TILE_SIZE];
        vstoreT(best_i[r], 0, bi);
        for (int c = 0; c < TILE_SIZE && ox + c < width; ++c)
            vis_id[y * width + ox + c] = bi[c];
#endif
    }
}

__kernel void fine_raster(__global const TriSetup *tris, __global const uint *tile_offsets,
                          __global const uint *tile_counts, __global const uint *tile_tris,
                          const int tiles_x, const int width, const int height,
                          __global float *vis_depth, const uint depth_base,
                          __global uint *vis_id)
{
    vis_depth += depth_base;
    fine_tile(tris, tile_offsets, tile_counts, tile_tris, tiles_x, width, height, vis_depth,
              vis_id, 0, 0, 0, 0, 0, 0, 0);
}

__kernel void fine_raster_masked(__global const TriSetup *tris,
                                 __global const uint *tile_offsets,
                                 __global const uint *tile_counts,
                                 __global const uint *tile_tris, const int tiles_x,
                                 const int width, const int height,
                                 __global const uint4 *src_tris, __global const float2 *uvs,
                                 __global const ObjectMaps *object_maps,
                                 __global const int4 *tex, __global const int4 *levels,
                                 __global const float4 *texels, __global float *vis_depth,
                                 const uint depth_base, __global uint *vis_id)
{
    vis_depth += depth_base;
    fine_tile(tris, tile_offsets, tile_counts, tile_tris, tiles_x, width, height, vis_depth,
              vis_id, 1, src_tris, uvs, object_maps, tex, levels, texels);
}
