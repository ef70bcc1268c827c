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
 * Or one launch (Merrill and Garland 2016, CUB's single-pass scan with decoupled look-back):
 *   scan_lookback(in, n, out, status, ticket, epoch, total)
 *                                     blocks as scan_counts, each taking its index from
 *                                     ticket[0] by atomic_inc in the order blocks start (so a
 *                                     block waits only on blocks that are running), publishing
 *                                     its total in status[block] and then, looking back over
 *                                     the blocks before it, its inclusive prefix; total[0] =
 *                                     the sum of all n counts.  Built where the device has
 *                                     cl_khr_int64_base_atomics.  The last block resets
 *                                     ticket[0] to 0.
 *                                     A status word is (value << 18 | epoch << 2 | flag), flag 1
 *                                     the block's own total, 2 its inclusive prefix: a word of
 *                                     another epoch (an earlier scan's) counts as not yet
 *                                     published, so status needs no clearing between scans,
 *                                     only at first use and when the host's epoch (1 .. 2^16 -
 *                                     1) wraps.  Sums are exact to 2^46 (a pass's records are
 *                                     at most 6 x 2^32).
 *   clear_lookback(status, blocks, ticket)
 *                                     status[0..blocks) = 0, ticket[0] = 0 (global size at
 *                                     least max(blocks, 1))
 * Each scan_* launch must have a local size of exactly SCAN_GROUP; global size = SCAN_GROUP x
 * blocks.  When one block is left, its sums[0] is the total of all n counts: the number the
 * host sizes its next buffer by, and the only value that travels.  Integer sums are exact,
 * so the result is the same bytes as numpy's cumsum.
 * Buffers
 *   in    uint[n]        counts               out   uint[n]   out: exclusive prefix sums
 *   sums  ulong[blocks]  out: block totals    offsets  ulong[blocks]  their exclusive scan
 *   status  ulong[blocks]  scan_lookback's block words (zero before first use)
 *   ticket  uint[1]        scan_lookback's next block index (zero before first use)
 *   total   ulong[1]       out: the sum of all n counts
 * Defines: SCAN_GROUP (default 256; a power of two).
 */
#include "clshade.h"

#ifndef SCAN_GROUP
#define SCAN_GROUP 256
#endif
#define SCAN_BLOCK (4 * SCAN_GROUP)

#ifdef cl_khr_int64_base_atomics
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#define SCAN_LOOKBACK 1
#else
#define SCAN_LOOKBACK 0
#endif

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

/* This work-item's four counts of block ``block``: v[0..4), their sum s; base, the first's
 * index. */
#define SCAN_LOAD(block)                                                                      \
    const uint base = (block) * SCAN_BLOCK + 4 * get_local_id(0);                             \
    ulong v[4];                                                                               \
    ulong s = 0ul;                                                                            \
    for (int k = 0; k < 4; ++k) {                                                             \
        v[k] = base + k < n ? (ulong)in[base + k] : 0ul;                                      \
        s += v[k];                                                                            \
    }

/* Their exclusive prefix sums to out, from p, this item's prefix. */
#define SCAN_STORE(OUT_T)                                                                     \
    for (int k = 0; k < 4; ++k) {                                                             \
        if (base + k < n)                                                                     \
            out[base + k] = (OUT_T)p;                                                         \
        p += v[k];                                                                            \
    }

#define SCAN_BODY(OUT_T)                                                                      \
    __local ulong tmp[SCAN_GROUP];                                                            \
    SCAN_LOAD(get_group_id(0))                                                                \
    ulong total;                                                                              \
    ulong p = group_exclusive_scan(s, tmp, &total);                                           \
    SCAN_STORE(OUT_T)                                                                         \
    if (get_local_id(0) == 0)                                                                 \
        sums[get_group_id(0)] = total;

__kernel __attribute__((reqd_work_group_size(SCAN_GROUP, 1, 1)))
void scan_counts(__global const uint *in, const uint n, __global uint *out,
                 __global ulong *sums)
{
    SCAN_BODY(uint)
}

__kernel __attribute__((reqd_work_group_size(SCAN_GROUP, 1, 1)))
void scan_sums(__global const ulong *in, const uint n, __global ulong *out,
               __global ulong *sums)
{
    SCAN_BODY(ulong)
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

#if SCAN_LOOKBACK
__kernel void clear_lookback(__global ulong *status, const uint blocks, __global uint *ticket)
{
    const uint i = get_global_id(0);
    if (i < blocks)
        status[i] = 0ul;
    if (i == 0)
        ticket[0] = 0u;
}

#define LOOKBACK_OWN 1ul
#define LOOKBACK_PREFIX 2ul
#define LOOKBACK_SHIFT 18              /* the value's place: 46 bits, exact to 2^46 */
#define LOOKBACK_TAG_MASK 0x3fffful  /* the epoch (16 bits) and the flag */

__kernel __attribute__((reqd_work_group_size(SCAN_GROUP, 1, 1)))
void scan_lookback(__global const uint *in, const uint n, __global uint *out,
                   volatile __global ulong *status, volatile __global uint *ticket,
                   const uint epoch, __global ulong *total)
{
    __local ulong tmp[SCAN_GROUP];
    __local uint block;
    __local ulong before;
    const uint blocks = (n + SCAN_BLOCK - 1) / SCAN_BLOCK;
    if (get_local_id(0) == 0) {
        const uint b = atomic_inc(ticket);
        if (b == blocks - 1)  /* the last ticket: every block has its own */
            atomic_xchg(ticket, 0u);
        block = b;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    const uint b = block;
    SCAN_LOAD(b)
    ulong sum;
    ulong p = group_exclusive_scan(s, tmp, &sum);
    if (get_local_id(0) == 0) {
        const ulong tag = (ulong)epoch << 2;
        ulong prefix = 0ul;
        if (b > 0) {
            atom_xchg(&status[b], (sum << LOOKBACK_SHIFT) | tag | LOOKBACK_OWN);
            for (uint j = b - 1;;) {
                const ulong w = atom_add(&status[j], 0ul);  /* an atomic read */
                if ((w & LOOKBACK_TAG_MASK) == (tag | LOOKBACK_PREFIX)) {
                    prefix += w >> LOOKBACK_SHIFT;
                    break;
                }
                if ((w & LOOKBACK_TAG_MASK) == (tag | LOOKBACK_OWN)) {
                    prefix += w >> LOOKBACK_SHIFT;
                    --j;  /* (block 0 publishes its prefix at once: j never passes it) */
                }
                /* else not yet published: read it again */
            }
        }
        atom_xchg(&status[b], ((prefix + sum) << LOOKBACK_SHIFT) | tag | LOOKBACK_PREFIX);
        if (b == blocks - 1)
            total[0] = prefix + sum;
        before = prefix;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    p += before;
    SCAN_STORE(uint)
}
#endif
