/* setup.cl — clipping and triangle setup, one work-item per source triangle.
 *
 * Each source triangle is clipped in homogeneous clip space against the near plane
 * (z <= w, reversed-Z) and a guard band (|x|, |y| <= GUARD_BAND * w), fanned back into
 * triangles, snapped to 1/256 pixel, culled (zero area, back faces if asked, no pixel centre
 * inside the bounding box, wholly beyond the far plane) and written as TriSetup records.
 * Run count_triangles first; an exclusive scan of its counts gives each source triangle the
 * first slot of its outputs, so the records stay in source order with no atomics (and a
 * triangle whose next offset is its own, which counted none, is not set up again).
 *
 * Why clip x/y only outside a guard band: vertices inside it snap to fixed point without
 * overflow, and clipping only the rare huge triangles keeps shared edges identical.  Every
 * new vertex is interpolated from the inside end of its edge towards the outside end, so two
 * triangles that share an edge compute bit-identical clipped vertices and never crack
 * (nvdiffrast issue #225 is the failure this avoids).
 *
 * Kernels
 *   count_triangles(clip, tris, ntris, width, height, cull, counts)
 *   setup_triangles(clip, tris, ntris, width, height, cull, offsets, out, sides)
 *   count_slots(clip, tris, ntris, width, height, cull, counts)
 *   setup_slots(clip, tris, ntris, width, height, cull, offsets, out, sides)
 *     count_triangles and setup_triangles with a slot reserved for every unclipped triangle,
 *     whether or not it makes a record (an empty box where it does not): the count is then
 *     the clip test alone (a quarter of count_triangles' time on a CPU) and the records
 *     keep their order, with holes the binning and rasterising skip.  One record slot a
 *     source triangle: for a host whose memory holds that many.  count_slots may run over
 *     part of the triangles: from a global offset, with ntris the end of the range.
 *   slot_offsets(offsets, start, n, first, given, copy)
 *     offsets[start + i] for i < n: first + i (copy 0), the slots of a run of triangles the
 *     host proved need no clipping (their objects' bounds; clshade/raster/clipfree.py), so
 *     count_slots need not count them; or given[first + i] (copy 1), the offsets the host
 *     computed from a run's counts (uploaded to given from 0: offsets is written by kernels
 *     alone, which Oclgrind's uninitialised-value check follows)
 *   setup_triangles_capped(clip, tris, ntris, width, height, cull, offsets, out, sides,
 *                          capacity, total, stats, slot, clear, nclear)
 *     the same after a device-side scan (scan.cl) whose total is total[0], for a host that
 *     sizes out from an earlier frame instead of reading the count back (it reads the total
 *     with the image, and renders again with more room if the records did not fit): writes
 *     only the records that fit out[0..capacity), gives out[total[0]..capacity) an empty
 *     bounding box (so binning launched over all capacity records skips the unused ones)
 *     and stats[slot] = total[0].  It also zeroes clear[0..nclear) (the bin counts of
 *     raster.cl, which bin_count adds to next: a launch fewer than clear_counts of its own).
 *     Global size: at least max(ntris, capacity).
 *   count_walk_small(clip, tris, ntris, width, height, cull, counts, depth, depth_base)
 *     count_triangles for a depth-only pass (a shadow map) with SMALL_SIDE > 0: the kernels
 *     above then make no record for an unclipped triangle whose box is under SMALL_SIDE
 *     pixels a side, and this one draws those as it counts, from their source triangles,
 *     into its depth (int bits) by a 32-bit atomic_max (small.h), as raster_small.cl's
 *     raster_small_depth draws a small record: the same depths, without writing or reading
 *     128-byte records, or setting the triangles up a second time.  The depth must hold
 *     -1.0 (empty) before, and the fine raster then merges into it (raster.cl's
 *     DEPTH_MERGE) rather than writing every sample.  With SMALL_SIDE 0 it draws nothing.
 *   clear_depth(depth, depth_base, n)
 *     depth[depth_base + i] = -1.0 (empty) for i < n: count_walk_small's depth, cleared
 *     before it draws
 * Buffers
 *   clip     float4[V]     clip-space vertex positions (vertex.cl)
 *   tris     uint4[T]      vertex indices i0, i1, i2 and the object index
 *   counts   uint[T]       out: number of TriSetup records triangle t produces (0..6)
 *   offsets  uint[T]       exclusive scan of counts
 *   out      TriSetup[]    out: records (clshade.h)
 *   sides    uchar[]       out: per record, its covered box's longer side in pixels (at most
 *                          255; 0: empty), for the bin kernels and raster_small.cl to tell a
 *                          record's size class without reading it
 *   total    ulong[1]      the number of records (the scan's total; device memory)
 *   stats    ulong[]       out: stats[slot] = total[0]
 *   cull     int           0: none, 1: back faces, 2: front faces (front = counter-clockwise
 *                          in normalised device coordinates, as OpenGL's default)
 *   depth    int[]         in/out: the fine raster's depth, as int bits (raster_small.cl),
 *                          H x W samples from depth[depth_base] on
 * Defines: GUARD_BAND (default 4.0f, in units of w); SMALL_SIDE (default 0: every triangle
 * gets its records); DEPTH_RECORDS (default 0; 1 for a depth-only pass without alpha masks:
 * each record's first half alone written, put_record).
 */
#include "clshade.h"

/* Snapping must give the same integers on every run and in the numpy reference of the tests:
 * no fused multiply-adds. */
#pragma OPENCL FP_CONTRACT OFF

#ifndef GUARD_BAND
#define GUARD_BAND 4.0f
#endif
#ifndef SMALL_SIDE
#define SMALL_SIDE 0
#endif
#ifndef DEPTH_RECORDS
#define DEPTH_RECORDS 0
#endif

#define MAX_POLY 9

typedef struct {
    float4 c;  /* clip position */
    float4 b;  /* barycentric coordinates in the source triangle (xyz) */
} ClipVert;

/* Signed distance to clip plane k; inside when >= 0. */
inline float plane_dist(const float4 c, const int k)
{
    switch (k) {
    case 0: return c.w - c.z;               /* near: z_ndc <= 1 */
    case 1: return GUARD_BAND * c.w - c.x;
    case 2: return GUARD_BAND * c.w + c.x;
    case 3: return GUARD_BAND * c.w - c.y;
    default: return GUARD_BAND * c.w + c.y;
    }
}

/* Sutherland-Hodgman against one plane; returns the new vertex count. */
/* excerpt: clip-plane */
inline int clip_plane(ClipVert *in, const int n, ClipVert *out, const int k)
{
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const ClipVert a = in[i];
        const ClipVert b = in[(i + 1) % n];
        const float da = plane_dist(a.c, k);
        const float db = plane_dist(b.c, k);
        const bool ia = da >= 0.0f, ib = db >= 0.0f;
        if (ia)
            out[m++] = a;
        if (ia != ib) {
            /* interpolate from the inside vertex: symmetric for both owners of the edge */
            const ClipVert s = ia ? a : b;
            const ClipVert o = ia ? b : a;
            const float ds = ia ? da : db;
            const float dout = ia ? db : da;
            const float t = ds / (ds - dout);
            ClipVert v;
            v.c = s.c + t * (o.c - s.c);
            v.b = s.b + t * (o.b - s.b);
            out[m++] = v;
        }
    }
    return m;
}
/* end excerpt */

/* pixel i's centre is at i*256 + 128: the covered pixel range of snapped box [lo, hi], by
 * arithmetic shifts, which floor (snapped coordinates inside the guard band are far from
 * int's limits).  Snapping rounds to nearest even by f_rint, which is convert_int_rte's
 * rounding but an instruction rather than a call on a CPU (clshade.h): these two and the
 * shifts made setup 1.6x faster on PoCL. */
inline int first_pixel(const int lo) { return -((SUBPIXEL_HALF - lo) >> SUBPIXEL_BITS); }
inline int last_pixel(const int hi) { return (hi - SUBPIXEL_HALF) >> SUBPIXEL_BITS; }

/* The record of a triangle that needs no clipping (the common case) into *rec (where rec
 * is not null); false where it makes none.  The general path below with its one fan
 * triangle, without the polygon arrays a work-item would keep in memory.  The same
 * arithmetic in the same order, so the records are the same bits. */
CLSHADE_ALWAYS_INLINE bool unclipped_record(const float4 c0, const float4 c1, const float4 c2,
                                            const uint src, const int width, const int height,
                                            const int cull, TriSetup *rec)
{
    const float sxs = (float)(width * SUBPIXEL_ONE);
    const float sys = (float)(height * SUBPIXEL_ONE);
    const float r0 = 1.0f / c0.w, r1 = 1.0f / c1.w, r2 = 1.0f / c2.w;
    const int2 s0 = (int2)((int)f_rint((c0.x * r0 * 0.5f + 0.5f) * sxs),
                           (int)f_rint((0.5f - c0.y * r0 * 0.5f) * sys));
    const int2 s1 = (int2)((int)f_rint((c1.x * r1 * 0.5f + 0.5f) * sxs),
                           (int)f_rint((0.5f - c1.y * r1 * 0.5f) * sys));
    const int2 s2 = (int2)((int)f_rint((c2.x * r2 * 0.5f + 0.5f) * sxs),
                           (int)f_rint((0.5f - c2.y * r2 * 0.5f) * sys));
    const long area = (long)(s1.x - s0.x) * (long)(s2.y - s0.y)
                      - (long)(s1.y - s0.y) * (long)(s2.x - s0.x);
    if (area == 0)
        return false;
    const bool back = area > 0;
    if ((cull == CULL_BACK && back) || (cull == CULL_FRONT && !back))
        return false;
    const int px0 = i_max(0, first_pixel(i_min(s0.x, i_min(s1.x, s2.x))));
    const int px1 = i_min(width - 1, last_pixel(i_max(s0.x, i_max(s1.x, s2.x))));
    const int py0 = i_max(0, first_pixel(i_min(s0.y, i_min(s1.y, s2.y))));
    const int py1 = i_min(height - 1, last_pixel(i_max(s0.y, i_max(s1.y, s2.y))));
    if (px0 > px1 || py0 > py1)
        return false;
    if (rec) {
        /* the vertices in the order that makes the area positive: 0, 1, 2 or 0, 2, 1 */
        const int2 sb = back ? s1 : s2, sc = back ? s2 : s1;
        TriSetup r;
        r.xy01 = (int4)(s0.x, s0.y, sb.x, sb.y);
        r.xy2f = (int4)(sc.x, sc.y, (int)src, back ? TRI_BACKFACING : 0);
        r.bbox = (int4)(px0, py0, px1, py1);
        r.depth = (float4)(c0.z * r0, back ? c1.z * r1 : c2.z * r2,
                           back ? c2.z * r2 : c1.z * r1, 1.0f / (float)(area > 0 ? area : -area));
        r.invw = (float4)(r0, back ? r1 : r2, back ? r2 : r1, 0.0f);
        r.bary0 = (float4)(1.0f, 0.0f, 0.0f, 0.0f);
        r.bary1 = back ? (float4)(0.0f, 1.0f, 0.0f, 0.0f) : (float4)(0.0f, 0.0f, 1.0f, 0.0f);
        r.bary2 = back ? (float4)(0.0f, 0.0f, 1.0f, 0.0f) : (float4)(0.0f, 1.0f, 0.0f, 0.0f);
        *rec = r;
    }
    return true;
}

/* sides[] of a record with covered box bb: its longer side in pixels, at most 255 */
inline uchar box_side(const int4 bb)
{
    return (uchar)i_min(255, i_max(bb.z - bb.x, bb.w - bb.y) + 1);
}

/* an empty record: a box with no pixel and side 0 */
inline void empty_record(__global TriSetup *out, __global uchar *sides, const uint at)
{
    out[at].bbox = (int4)(0, 0, -1, -1);
    sides[at] = 0;
}

/* a record's box under SMALL_SIDE pixels a side (raster.cl's IS_SMALL) */
inline bool small_record_box(const int px0, const int py0, const int px1, const int py1)
{
    return SMALL_SIDE > 0 && px1 - px0 < SMALL_SIDE && py1 - py0 < SMALL_SIDE;
}

/* record r into out[at]: whole, or with DEPTH_RECORDS (a depth-only pass) the half that
 * the depth alone needs (positions, flags, box, depths and 1 / area: its first 64 bytes,
 * one cache line), the rest left as it was (the eye-space attributes' 1/w and barycentric
 * coordinates: written for nothing there, and a second line of memory traffic a record) */
inline void put_record(__global TriSetup *out, const uint at, const TriSetup r)
{
#if DEPTH_RECORDS
    out[at].xy01 = r.xy01;
    out[at].xy2f = r.xy2f;
    out[at].bbox = r.bbox;
    out[at].depth = r.depth;
#else
    out[at] = r;
#endif
}

/* Set up a triangle that needs no clipping: its record to out[first] (where out is not
 * null and first is under capacity); returns how many it makes (0 or 1).  With SMALL_SIDE
 * (a depth-only pass with small triangles) a small one makes none: count_walk_small
 * draws it from its source triangle as it counts.  Always inlined: PoCL kept it a call,
 * its record going through the stack (setup_slots ran slower so). */
CLSHADE_ALWAYS_INLINE uint process_unclipped(const float4 c0, const float4 c1, const float4 c2,
                                             const uint src, const int width, const int height,
                                             const int cull, __global TriSetup *out,
                                             __global uchar *sides, const uint first,
                                             const uint capacity)
{
    TriSetup r;
    if (!unclipped_record(c0, c1, c2, src, width, height, cull, &r))
        return 0;
    if (small_record_box(r.bbox.x, r.bbox.y, r.bbox.z, r.bbox.w))
        return 0;
    if (out && first < capacity) {
        put_record(out, first, r);
        sides[first] = box_side(r.bbox);
    }
    return 1;
}

/* inside every clip plane (near and the guard band's four) */
inline bool unclipped(const float4 c)
{
    return c.w - c.z >= 0.0f && GUARD_BAND * c.w - c.x >= 0.0f && GUARD_BAND * c.w + c.x >= 0.0f
           && GUARD_BAND * c.w - c.y >= 0.0f && GUARD_BAND * c.w + c.y >= 0.0f;
}

/* Clip, fan and set up one source triangle.  Writes records to out[first..] when out is not
 * null; returns how many it produces.  count_triangles and setup_triangles share this code
 * so their counts always agree. */
inline uint process_triangle(__global const float4 *clip, const uint4 tri, const uint src,
                             const int width, const int height, const int cull,
                             __global TriSetup *out, __global uchar *sides, const uint first,
                             const uint capacity)
{
    const float4 c0 = clip[tri.x], c1 = clip[tri.y], c2 = clip[tri.z];
    /* wholly beyond the far plane (z_ndc < 0 at every vertex) */
    if (c0.z < 0.0f && c1.z < 0.0f && c2.z < 0.0f)
        return 0;
    if (unclipped(c0) && unclipped(c1) && unclipped(c2))
        return process_unclipped(c0, c1, c2, src, width, height, cull, out, sides, first,
                                 capacity);

    ClipVert pa[MAX_POLY], pb[MAX_POLY];
    pa[0].c = c0; pa[0].b = (float4)(1.0f, 0.0f, 0.0f, 0.0f);
    pa[1].c = c1; pa[1].b = (float4)(0.0f, 1.0f, 0.0f, 0.0f);
    pa[2].c = c2; pa[2].b = (float4)(0.0f, 0.0f, 1.0f, 0.0f);

    int n = 3;
    for (int k = 0; k < 5 && n >= 3; ++k) {
        bool need = false;
        for (int i = 0; i < n; ++i)
            need |= plane_dist(pa[i].c, k) < 0.0f;
        if (!need)
            continue;
        n = clip_plane(pa, n, pb, k);
        for (int i = 0; i < n; ++i)
            pa[i] = pb[i];
    }
    if (n < 3)
        return 0;

    /* snap every polygon vertex once */
    int2 s[MAX_POLY];
    float zn[MAX_POLY], iw[MAX_POLY];
    const float sxs = (float)(width * SUBPIXEL_ONE);
    const float sys = (float)(height * SUBPIXEL_ONE);
    for (int i = 0; i < n; ++i) {
        const float4 c = pa[i].c;
        const float rw = 1.0f / c.w;
        const float nx = c.x * rw, ny = c.y * rw;
        s[i] = (int2)((int)f_rint((nx * 0.5f + 0.5f) * sxs),
                      (int)f_rint((0.5f - ny * 0.5f) * sys));
        zn[i] = c.z * rw;
        iw[i] = rw;
    }

    uint produced = 0;
    for (int i = 1; i + 1 < n; ++i) {
        int a = 0, b = i, c = i + 1;
        const long area = (long)(s[b].x - s[a].x) * (long)(s[c].y - s[a].y)
                          - (long)(s[b].y - s[a].y) * (long)(s[c].x - s[a].x);
        if (area == 0)
            continue;
        /* y points down on screen: counter-clockwise in NDC has negative area here */
        const bool back = area > 0;
        if ((cull == CULL_BACK && back) || (cull == CULL_FRONT && !back))
            continue;
        if (!back) {  /* order the vertices so the area is positive */
            const int t = b; b = c; c = t;
        }
        const int xmin = i_min(s[a].x, i_min(s[b].x, s[c].x));
        const int xmax = i_max(s[a].x, i_max(s[b].x, s[c].x));
        const int ymin = i_min(s[a].y, i_min(s[b].y, s[c].y));
        const int ymax = i_max(s[a].y, i_max(s[b].y, s[c].y));
        const int px0 = i_max(0, first_pixel(xmin)), px1 = i_min(width - 1, last_pixel(xmax));
        const int py0 = i_max(0, first_pixel(ymin)), py1 = i_min(height - 1, last_pixel(ymax));
        if (px0 > px1 || py0 > py1)
            continue;
        if (out && first + produced < capacity) {
            TriSetup r;
            r.xy01 = (int4)(s[a].x, s[a].y, s[b].x, s[b].y);
            r.xy2f = (int4)(s[c].x, s[c].y, (int)src, back ? TRI_BACKFACING : 0);
            r.bbox = (int4)(px0, py0, px1, py1);
            r.depth = (float4)(zn[a], zn[b], zn[c], 1.0f / (float)(area > 0 ? area : -area));
            r.invw = (float4)(iw[a], iw[b], iw[c], 0.0f);
            r.bary0 = pa[a].b;
            r.bary1 = pa[b].b;
            r.bary2 = pa[c].b;
            put_record(out, first + produced, r);
            sides[first + produced] = box_side(r.bbox);
        }
        ++produced;
    }
    return produced;
}

__kernel void count_triangles(__global const float4 *clip, __global const uint4 *tris,
                              const uint ntris, const int width, const int height,
                              const int cull, __global uint *counts)
{
    const uint t = get_global_id(0);
    if (t >= ntris)
        return;
    counts[t] = process_triangle(clip, tris[t], t, width, height, cull, 0, 0, 0, 0u);
}

__kernel void setup_triangles(__global const float4 *clip, __global const uint4 *tris,
                              const uint ntris, const int width, const int height,
                              const int cull, __global const uint *offsets,
                              __global TriSetup *out, __global uchar *sides)
{
    const uint t = get_global_id(0);
    if (t >= ntris)
        return;
    /* a triangle counted no record (culled, off screen, or small and drawn as counted:
     * count_walk_small) is not set up again: the next offset is its own */
    const uint first = offsets[t];
    if (t + 1 < ntris && offsets[t + 1] == first)
        return;
    process_triangle(clip, tris[t], t, width, height, cull, out, sides, first, 0xFFFFFFFFu);
}

__kernel void count_slots(__global const float4 *clip, __global const uint4 *tris,
                          const uint ntris, const int width, const int height, const int cull,
                          __global uint *counts)
{
    const uint t = get_global_id(0);
    if (t >= ntris)
        return;
    const uint4 tri = tris[t];
    if (unclipped(clip[tri.x]) && unclipped(clip[tri.y]) && unclipped(clip[tri.z]))
        counts[t] = 1u;  /* reserved: setup_slots writes a record or an empty box */
    else
        counts[t] = process_triangle(clip, tri, t, width, height, cull, 0, 0, 0, 0u);
}

__kernel void setup_slots(__global const float4 *clip, __global const uint4 *tris,
                          const uint ntris, const int width, const int height, const int cull,
                          __global const uint *offsets, __global TriSetup *out,
                          __global uchar *sides)
{
    const uint t = get_global_id(0);
    if (t >= ntris)
        return;
    const uint4 tri = tris[t];
    const float4 c0 = clip[tri.x], c1 = clip[tri.y], c2 = clip[tri.z];
    const uint first = offsets[t];
    if (unclipped(c0) && unclipped(c1) && unclipped(c2)) {
        /* as process_triangle: wholly beyond the far plane makes nothing */
        const bool far = c0.z < 0.0f && c1.z < 0.0f && c2.z < 0.0f;
        if (far || !process_unclipped(c0, c1, c2, t, width, height, cull, out, sides, first,
                                      0xFFFFFFFFu))
            empty_record(out, sides, first);  /* the reserved slot, empty */
    } else {
        process_triangle(clip, tri, t, width, height, cull, out, sides, first, 0xFFFFFFFFu);
    }
}

__kernel void slot_offsets(__global uint *offsets, const uint start, const uint n,
                           const uint first, __global const uint *given, const int copy)
{
    const uint i = get_global_id(0);
    if (i >= n)
        return;
    if (copy)
        offsets[start + i] = given[first + i];
    else
        offsets[start + i] = first + i;
}

__kernel void setup_triangles_capped(__global const float4 *clip, __global const uint4 *tris,
                                     const uint ntris, const int width, const int height,
                                     const int cull, __global const uint *offsets,
                                     __global TriSetup *out, __global uchar *sides,
                                     const uint capacity,
                                     __global const ulong *total, __global ulong *stats,
                                     const uint slot, __global uint *clear, const uint nclear)
{
    const uint t = get_global_id(0);
    const ulong n = total[0];
    if (t == 0)
        stats[slot] = n;
    for (uint i = t; i < nclear; i += get_global_size(0))
        clear[i] = 0u;  /* the bin counts, for the binning that follows */
    if (t < capacity && t >= n)
        empty_record(out, sides, t);  /* no tiles: binning returns at once */
    if (t >= ntris)
        return;
    /* as setup_triangles: no second setup for a triangle that counted no record */
    const uint first = offsets[t];
    if ((t + 1 < ntris ? (ulong)offsets[t + 1] : n) == (ulong)first)
        return;
    process_triangle(clip, tris[t], t, width, height, cull, out, sides, first, capacity);
}

/* the walk's depths as raster_small.cl and the fine raster compute them (OpenCL C's
 * default, contraction on), not as the snapping above: the same bits on every path */
#pragma OPENCL FP_CONTRACT ON
#include "small.h"

__kernel void clear_depth(__global float *depth, const uint depth_base, const uint n)
{
    const uint i = get_global_id(0);
    if (i < n)
        depth[depth_base + i] = -1.0f;
}

__kernel void count_walk_small(__global const float4 *clip, __global const uint4 *tris,
                               const uint ntris, const int width, const int height,
                               const int cull, __global uint *counts,
                               volatile __global int *depth, const uint depth_base)
{
    depth += depth_base;
    const uint t = get_global_id(0);
    if (t >= ntris)
        return;
    const uint4 tri = tris[t];
    const float4 c0 = clip[tri.x], c1 = clip[tri.y], c2 = clip[tri.z];
    /* process_triangle's unclipped case, the small triangles drawn rather than left out */
    if (!(c0.z < 0.0f && c1.z < 0.0f && c2.z < 0.0f)
        && unclipped(c0) && unclipped(c1) && unclipped(c2)) {
        TriSetup r;
        uint n = 0;
        if (unclipped_record(c0, c1, c2, t, width, height, cull, &r)) {
            if (small_record_box(r.bbox.x, r.bbox.y, r.bbox.z, r.bbox.w))
                walk_small_depth(r, r.bbox, width, depth);
            else
                n = 1;
        }
        counts[t] = n;
        return;
    }
    counts[t] = process_triangle(clip, tri, t, width, height, cull, 0, 0, 0, 0u);
}
