/* scan.cl — exclusive prefix sums on the device, so that a GPU's counts (triangles per source
 * triangle, triangles per tile) never travel to the host and back.
 *
 * Three launches scan n counts (Blelloch 1990, as in CUB's reduce-then-scan, without the
 * decoupled look-back):
 *   scan_counts(in, n, out, sums)     one work-group of SCAN_GROUP work-items per block of
 *                                     SCAN_BLOCK = 4 x SCAN_GROUP counts: out = the exclusive
 *                                     scan within the block, sums[block] = the block's total
 *   scan_sums(in, n, out, sums)       the same over ulong block totals (64-bit, so a frame's
 *                                     total never wraps); applied until one block remains
 *   add_offsets(out, n, offsets)      out[i] += offsets[i / SCAN_BLOCK] (uint out) and
 *   add_sum_offsets(out, n, offsets)  ... for the ulong levels
 * Each scan_* launch must have a local size of exactly SCAN_GROUP; global size = SCAN_GROUP x
 * blocks.  When one block is left, its sums[0] is the total of all n counts: the number the
 * host sizes its next buffer by, and the only value that travels.  Integer sums are exact,
 * so the result is the same bytes as numpy's cumsum.
 * Buffers
 *   in    uint[n]        counts               out   uint[n]   out: exclusive prefix sums
 *   sums  ulong[blocks]  out: block totals    offsets  ulong[blocks]  their exclusive scan
 * Defines: SCAN_GROUP (default 256; a power of two).
 */
#include "clshade.h"

#ifndef SCAN_GROUP
#define SCAN_GROUP 256
#endif
#define SCAN_BLOCK (4 * SCAN_GROUP)

/* Exclusive scan of one value per work-item across the work-group (Hillis-Steele in local
 * memory); returns this item's prefix and writes the group's total to *total. */
inline ulong group_exclusive_scan(const ulong v, __local ulong *tmp, ulong *total)
{
    const int l = get_local_id(0);
    tmp[l] = v;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (int d = 1; d < SCAN_GROUP; d <<= 1) {
        const ulong add = l >= d ? tmp[l - d] : 0ul;
        barrier(CLK_LOCAL_MEM_FENCE);
        tmp[l] += add;
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    *total = tmp[SCAN_GROUP - 1];
    return tmp[l] - v;
}

#define SCAN_BODY(IN_T, OUT_T)                                                                \
    __local ulong tmp[SCAN_GROUP];                                                            \
    const uint base = get_group_id(0) * SCAN_BLOCK + 4 * get_local_id(0);                     \
    ulong v[4];                                                                               \
    ulong s = 0ul;                                                                            \
    for (int k = 0; k < 4; ++k) {                                                             \
        v[k] = base + k < n ? (ulong)in[base + k] : 0ul;                                      \
        s += v[k];                                                                            \
    }                                                                                         \
    ulong total;                                                                              \
    ulong p = group_exclusive_scan(s, tmp, &total);                                           \
    for (int k = 0; k < 4; ++k) {                                                             \
        if (base + k < n)                                                                     \
            out[base + k] = (OUT_T)p;                                                         \
        p += v[k];                                                                            \
    }                                                                                         \
    if (get_local_id(0) == 0)                                                                 \
        sums[get_group_id(0)] = total;

__kernel __attribute__((reqd_work_group_size(SCAN_GROUP, 1, 1)))
void scan_counts(__global const uint *in, const uint n, __global uint *out,
                 __global ulong *sums)
{
    SCAN_BODY(uint, uint)
}

__kernel __attribute__((reqd_work_group_size(SCAN_GROUP, 1, 1)))
void scan_sums(__global const ulong *in, const uint n, __global ulong *out,
               __global ulong *sums)
{
    SCAN_BODY(ulong, ulong)
}

__kernel void add_offsets(__global uint *out, const uint n, __global const ulong *offsets)
{
    const uint i = get_global_id(0);
    if (i < n)
        out[i] += (uint)offsets[i / SCAN_BLOCK];
}

__kernel void add_sum_offsets(__global ulong *out, const uint n, __global const ulong *offsets)
{
    const uint i = get_global_id(0);
    if (i < n)
        out[i] += offsets[i / SCAN_BLOCK];
}
