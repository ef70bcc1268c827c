/* shadow.h — light-space comparison against shadow maps, with the filters of the thesis and
 * after it.  Included by lighting.h when SHADOW_MASK is non-zero.
 *
 * A camera eye-space point P is taken to a face's clip space by ShadowFace.eye_to_clip (the
 * thesis's T = Bias * P_light * V_light, eq. 4.5-4.6, times the inverse camera view), and its
 * light-space depth compared with the map's: lit where the stored surface is no nearer.
 * Comparisons are made in the map's own reversed z_ndc: the receiver's biased linear depth is
 * converted once, so each tap is one load and one compare.
 *
 * Self-shadowing ("acne", the thesis's Fig. 14) is kept away by three terms, all in units of
 * the receiver's shadow-map texel so they need no tuning per scene: the receiver moves along
 * its normal by `normal offset` texels before the lookup, and its depth is pulled towards the
 * light by `constant + slope * tan(theta)` texels (theta between normal and light, tan capped
 * at 10 so grazing light gets no unbounded bias).  Filters that read around the centre
 * compare each tap against the receiver's tangent plane at that tap (receiver-plane depth,
 * Isidoro 2006), so wide kernels on sloped receivers do not shadow themselves.
 *
 * Filters (SHADOW_FILTER, with SHADOW_TAPS):
 *   0 hard       one comparison at the nearest texel
 *   1 pcf        K x K comparisons at the nearest texels, offsets -(K-1)/2 .. (K-1)/2 texels:
 *                the thesis's PCF (K = 2, 4, 8 gives its 4, 16 and 64 taps)
 *   2 bilinear   K x K bilinearly weighted 2x2 comparisons (what a GPU's shadow sampler does)
 *   3 disk       N comparisons on a Vogel disk of SHADOW_RADIUS texels, rotated per pixel by
 *                interleaved gradient noise (Jimenez 2014), so banding becomes fine noise
 *   4 pcss       percentage-closer soft shadows (Fernando 2005): a blocker search, then a disk
 *                filter whose radius grows with (receiver - blocker) / blocker * light size
 */
#ifndef CLSHADE_SHADOW_H
#define CLSHADE_SHADOW_H
#include "clshade.h"

/* SHADOW_FILTER values. */
#define SHADOW_HARD 0
#define SHADOW_PCF 1
#define SHADOW_BILINEAR 2
#define SHADOW_DISK 3
#define SHADOW_PCSS 4

#ifndef SHADOW_FILTER
#define SHADOW_FILTER 1
#endif
#ifndef SHADOW_TAPS
#define SHADOW_TAPS 4
#endif
#ifndef SHADOW_RADIUS
#define SHADOW_RADIUS 2.0f
#endif
#define PCSS_MAX_RADIUS 32.0f
#define PCSS_SEARCH_TAPS 16
#define GOLDEN_ANGLE 2.39996323f

/* PCF_ROWS_4 (1, the default): PCF compares a row's taps four at a time, in vectors, where
 * SHADOW_TAPS is a multiple of 4; 0: one at a time (the same count) */
#ifndef PCF_ROWS_4
#define PCF_ROWS_4 1
#endif
/* four consecutive floats from p, aligned as a float (clang: a plain load, not vload4,
 * which a CPU driver may leave a call) */
#if defined(__clang__)
typedef float4 float4_unaligned __attribute__((aligned(4)));
#define ROW4(p) (*(__global const float4_unaligned *)(p))
#else
#define ROW4(p) vload4(0, (p))
#endif

inline float sm_fetch(__global const float *atlas, const int4 map, const int x, const int y)
{
    if (x < 0 || y < 0 || x >= map.y || y >= map.z)
        return -1.0f;  /* outside the map: nothing there */
    return atlas[map.x + y * map.y + x];
}

/* 1 if lit: the stored surface is no nearer than the receiver (reversed z: nearer = larger) */
inline float sm_tap(__global const float *atlas, const int4 map, const float x, const float y,
                    const float zr)
{
    return sm_fetch(atlas, map, (int)f_floor(x), (int)f_floor(y)) <= zr ? 1.0f : 0.0f;
}

inline float sm_bilinear(__global const float *atlas, const int4 map, const float x,
                         const float y, const float zr)
{
    const float fx = x - 0.5f, fy = y - 0.5f;
    const float x0 = f_floor(fx), y0 = f_floor(fy);
    const float ax = fx - x0, ay = fy - y0;
    const int ix = (int)x0, iy = (int)y0;
    const float a = sm_fetch(atlas, map, ix, iy) <= zr ? 1.0f : 0.0f;
    const float b = sm_fetch(atlas, map, ix + 1, iy) <= zr ? 1.0f : 0.0f;
    const float c = sm_fetch(atlas, map, ix, iy + 1) <= zr ? 1.0f : 0.0f;
    const float d = sm_fetch(atlas, map, ix + 1, iy + 1) <= zr ? 1.0f : 0.0f;
    return f_mix(f_mix(a, b, ax), f_mix(c, d, ax), ay);
}

/* A face's depth conversions, from its near n and far fa planes (ortho: orthographic, else
 * perspective): z_ndc to linear depth, and back */
inline float sm_linear_of(const float n, const float fa, const int ortho, const float z)
{
    return ortho ? fa - z * (fa - n) : n * fa / (z * (fa - n) + n);
}
inline float sm_linear(const ShadowFace f, const float z)
{
    return sm_linear_of(f.range.x, f.range.y, f.map.w, z);
}

inline float sm_ndc_of(const float n, const float fa, const int ortho, const float d)
{
    return ortho ? (fa - d) / (fa - n) : (n * fa / f_fmax(d, 1e-30f) - n) / (fa - n);
}
inline float sm_ndc(const ShadowFace f, const float d)
{
    return sm_ndc_of(f.range.x, f.range.y, f.map.w, d);
}

/* Vogel disk taps: tap i at radius sqrt((i + 0.5) / n), angle i * golden angle + rot.  The
 * angle advances by a fixed rotation, so a filter costs one sine and one cosine per pixel, not
 * per tap. */
#define VOGEL_COS_G (-0.73736888f) /* cos(golden angle) */
#define VOGEL_SIN_G 0.67549029f    /* sin(golden angle) */

/* A receiver's tangent plane in one face (receiver-plane depth bias, Isidoro 2006): its biased
 * depth `z` in the map's z_ndc at map position (x, y), changing by `g` per texel step, so each
 * offset tap compares against the receiver's own plane there instead of its centre's depth.
 * A plane's z_ndc is an affine function of map position under a perspective projection as
 * under an orthographic one (z_ndc is affine in 1/w, and 1/w is affine across a projected
 * plane), so a tap's depth is one multiply-add away, exact for flat receivers. */
typedef struct {
    float x, y, z;
    float2 g;
} Receiver;

inline float rp_z(const Receiver r, const float ox, const float oy)
{
    return r.z + r.g.x * ox + r.g.y * oy;
}

/* d z_ndc / d linear depth at linear depth d (negative: reversed z) */
inline float sm_ndc_slope_of(const float n, const float fa, const int ortho, const float d)
{
    return ortho ? -1.0f / (fa - n) : -n * fa / (f_fmax(d * d, 1e-30f) * (fa - n));
}
inline float sm_ndc_slope(const ShadowFace f, const float d)
{
    return sm_ndc_slope_of(f.range.x, f.range.y, f.map.w, d);
}

inline float disk_filter(__global const float *atlas, const ShadowFace f, const Receiver rc,
                         const float radius, const float rot, const int n)
{
    float lit = 0.0f;
    float cs = cos(rot), sn = sin(rot); /* not sincos: see docs/precision.md */
    for (int i = 0; i < n; ++i) {
        const float r = radius * f_sqrt(((float)i + 0.5f) / (float)n);
        const float ox = r * cs, oy = r * sn;
        lit += sm_tap(atlas, f.map, rc.x + ox, rc.y + oy, rp_z(rc, ox, oy));
        const float c2 = cs * VOGEL_COS_G - sn * VOGEL_SIN_G;
        sn = sn * VOGEL_COS_G + cs * VOGEL_SIN_G;
        cs = c2;
    }
    return lit / (float)n;
}

/* The hard and PCF filters' taps for receiver rc in map (its first texel in the atlas, its
 * width and height): the comparisons on a grid of texels around (rc.x, rc.y), the part of a
 * lookup that reads the map (shadow_visibility's; and shade.cl's scalar lanes', which find
 * a run's receivers at once, lighting_scalar.h's s_receiver, and then take each one's taps
 * here). */
#if SHADOW_FILTER == SHADOW_HARD || SHADOW_FILTER == SHADOW_PCF
CLSHADE_ALWAYS_INLINE float grid_taps(__global const float *atlas, const int4 map,
                                      const Receiver rc)
{
    const float x = rc.x, y = rc.y;
#if SHADOW_FILTER == SHADOW_HARD
    return sm_tap(atlas, map, x, y, rp_z(rc, 0.0f, 0.0f));
#else
/* excerpt: pcf-grid */
    /* tap (i, j) is at offset (i - (K-1)/2, j - (K-1)/2): texel (x0 + i, y0 + j) */
    const float o0 = -0.5f * (SHADOW_TAPS - 1);
    const int x0 = (int)f_floor(x + o0), y0 = (int)f_floor(y + o0);
    /* the taps that pass, counted as an integer: the same value as a float sum of ones (exact
     * below 2^24), in any order, so the compiler may compare a row of taps at once */
    int lit = 0;
    if (x0 >= 0 && y0 >= 0 && x0 + SHADOW_TAPS <= map.y && y0 + SHADOW_TAPS <= map.z) {
        /* the whole footprint inside the map, as it mostly is: no bounds check per tap */
        __global const float *row = atlas + map.x + y0 * map.y + x0;
#if PCF_ROWS_4 && SHADOW_TAPS % 4 == 0
        /* four taps of a row at a time against rp_z's depths, counted in four lanes (-1 a
         * tap that passes) and added up once: the same count */
        const float4 ox = (float4)(o0, o0 + 1.0f, o0 + 2.0f, o0 + 3.0f);
        int4 pass = (int4)(0);
        for (int j = 0; j < SHADOW_TAPS; ++j, row += map.y)
            for (int i = 0; i < SHADOW_TAPS; i += 4)
                pass += ROW4(row + i)
                        <= rc.z + rc.g.x * (ox + (float)i) + rc.g.y * (o0 + (float)j);
        lit = -(pass.x + pass.y + pass.z + pass.w);
#else
        for (int j = 0; j < SHADOW_TAPS; ++j, row += map.y)
            for (int i = 0; i < SHADOW_TAPS; ++i)
                lit += row[i] <= rp_z(rc, o0 + (float)i, o0 + (float)j) ? 1 : 0;
#endif
    } else {
        for (int j = 0; j < SHADOW_TAPS; ++j)
            for (int i = 0; i < SHADOW_TAPS; ++i)
                lit += sm_fetch(atlas, map, x0 + i, y0 + j)
                       <= rp_z(rc, o0 + (float)i, o0 + (float)j) ? 1 : 0;
    }
    return (float)lit / (float)(SHADOW_TAPS * SHADOW_TAPS);
/* end excerpt */
#endif
}
#endif

/* GRID_ROWS (1 where the PCF filter compares a row's taps four at a time): grid_taps's
 * inside case split in two for callers that find a run's footprints first (shade.cl's lanes):
 * GRID_X(a), tap a's offset across a row, as grid_taps forms it, and grid_rows, the rows'
 * comparisons from a footprint's first texel, given each tap's rz + gx * GRID_X(a) (across)
 * and the receiver's slope down the rows (gy): grid_taps's count, to the bit. */
#if SHADOW_FILTER == SHADOW_PCF && PCF_ROWS_4 && SHADOW_TAPS % 4 == 0
#define GRID_ROWS 1
#define GRID_O0 (-0.5f * (SHADOW_TAPS - 1))
#define GRID_X(a) ((GRID_O0 + (float)((a) & 3)) + (float)((a) & ~3))
#if defined(__clang__)
typedef float4 float4_private_unaligned __attribute__((aligned(4)));
#define PRIVATE4(p) (*(const float4_private_unaligned *)(p))
#else
#define PRIVATE4(p) vload4(0, (p))
#endif
CLSHADE_ALWAYS_INLINE float grid_rows(__global const float *row, const int width,
                                      const float *across, const float gy)
{
    int4 pass = (int4)(0);
#pragma unroll
    for (int j = 0; j < SHADOW_TAPS; ++j, row += width)
#pragma unroll
        for (int i = 0; i < SHADOW_TAPS; i += 4)
            pass += ROW4(row + i) <= PRIVATE4(across + i) + gy * (GRID_O0 + (float)j);
    return (float)(-(pass.x + pass.y + pass.z + pass.w)) / (float)(SHADOW_TAPS * SHADOW_TAPS);
}
#else
#define GRID_ROWS 0
#endif

/* map x, y (texels) and linear depth of eye-space point p in face f */
inline float3 face_point(const ShadowFace f, const float3 p)
{
    const float4 c = mat4_mul(f.eye_to_clip, (float4)(p, 1.0f));
    return (float3)((c.x / c.w * 0.5f + 0.5f) * (float)f.map.y,
                    (0.5f - c.y / c.w * 0.5f) * (float)f.map.z,
                    f.map.w ? sm_linear(f, c.z) : c.w);
}

/* Visibility of light l (0 shadowed .. 1 lit) at eye-space P with unit normal N, L the unit
 * vector to the light; rot is a per-pixel rotation for the disk filters. */
CLSHADE_ALWAYS_INLINE float shadow_visibility(const float3 P, const float3 N, const float3 L,
                                              const Light l, __global const ShadowFace *faces,
                                              __global const float *atlas, const float rot)
{
    /* cube maps: the face whose axis is nearest the direction to P has the largest w */
    int fi = l.kind.y;
    if (l.kind.z > 1) {
        float best = -INFINITY;
        for (int k = 0; k < l.kind.z; ++k) {
            const float w = dot4(faces[l.kind.y + k].eye_to_clip.r[3], (float4)(P, 1.0f));
            if (w > best) {
                best = w;
                fi = l.kind.y + k;
            }
        }
    }
    /* excerpt: shadow-lookup */
    const ShadowFace f = faces[fi];
    const float4 c0 = mat4_mul(f.eye_to_clip, (float4)(P, 1.0f));
    const float texel = f.range.z * (f.map.w ? 1.0f : c0.w);
    const float ndl = f_clamp(dot3(N, L), 0.0f, 1.0f);
    const float tan_t = f_fmin(f_sqrt(1.0f - ndl * ndl) / f_fmax(ndl, 1e-4f), 10.0f);
    const float3 Q = P + N * (l.shadow.z * texel);  /* moved along the normal */
    const float3 q = face_point(f, Q);
    const float d = q.z - texel * (l.shadow.x + l.shadow.y * tan_t);  /* biased, linear */
    Receiver rc = {q.x, q.y, sm_ndc(f, d), (float2)(0.0f)};
    /* end excerpt */
#if SHADOW_FILTER != SHADOW_HARD
    {
        /* The receiver's plane through Q in the face's clip space, p.x X + p.y Y + p.z Z +
         * p.w W = 0, is z_ndc = -(p.x x_ndc + p.y y_ndc + p.w) / p.z: its z_ndc per texel
         * step, with x_ndc = 2 x / width - 1 and y_ndc = 1 - 2 y / height. */
        const float4 p = mat4_mul(f.plane_to_clip, (float4)(N, -dot3(N, Q)));
        if (f_fabs(p.z) > 1e-30f) {
            float2 g = (float2)(-2.0f * p.x / (float)f.map.y, 2.0f * p.y / (float)f.map.z) / p.z;
            /* tan(theta) <= 10, as above: at most 10 texels of linear depth per texel */
            const float gl = length2(g), cap = 10.0f * texel * f_fabs(sm_ndc_slope(f, d));
            rc.g = gl > cap ? g * (cap / gl) : g;
        }
    }
#endif
#if SHADOW_FILTER == SHADOW_HARD || SHADOW_FILTER == SHADOW_PCF
    return grid_taps(atlas, f.map, rc);
#else
    const float x = rc.x, y = rc.y;
#if SHADOW_FILTER == SHADOW_BILINEAR
    float lit = 0.0f;
    for (int j = 0; j < SHADOW_TAPS; ++j)
        for (int i = 0; i < SHADOW_TAPS; ++i) {
            const float ox = (float)i - 0.5f * (SHADOW_TAPS - 1);
            const float oy = (float)j - 0.5f * (SHADOW_TAPS - 1);
            lit += sm_bilinear(atlas, f.map, x + ox, y + oy, rp_z(rc, ox, oy));
        }
    return lit / (float)(SHADOW_TAPS * SHADOW_TAPS);
#elif SHADOW_FILTER == SHADOW_DISK
    return disk_filter(atlas, f, rc, SHADOW_RADIUS, rot, SHADOW_TAPS);
#else
    /* PCSS.  Texel world size at the receiver is `texel`; the light's size term is l.shadow.w:
     * a diameter in world units (perspective) or tan(angular diameter) (orthographic). */
    const float ls = l.shadow.w;
    /* blockers up to 4x nearer the light than the receiver (perspective) are searched for */
    const float search = f_clamp(f.map.w ? 0.5f * (q.z - f.range.x) * ls / texel
                                        : 1.5f * ls / texel, 1.0f, PCSS_MAX_RADIUS);
    float sum = 0.0f;
    int found = 0;
    float cs = cos(rot), sn = sin(rot); /* not sincos: see docs/precision.md */
    for (int i = 0; i < PCSS_SEARCH_TAPS; ++i) {
        const float r = search * f_sqrt(((float)i + 0.5f) / (float)PCSS_SEARCH_TAPS);
        const float ox = r * cs, oy = r * sn;
        const float z = sm_fetch(atlas, f.map, (int)f_floor(x + ox), (int)f_floor(y + oy));
        if (z > rp_z(rc, ox, oy)) {
            sum += sm_linear(f, z);
            ++found;
        }
        const float c2 = cs * VOGEL_COS_G - sn * VOGEL_SIN_G;
        sn = sn * VOGEL_COS_G + cs * VOGEL_SIN_G;
        cs = c2;
    }
    if (found == 0)
        return 1.0f;
    const float db = sum / (float)found;
    const float penumbra = f.map.w ? (q.z - db) * ls : (q.z - db) * ls / f_fmax(db, 1e-30f);
    const float radius = f_clamp(0.5f * penumbra / texel, 1.0f, PCSS_MAX_RADIUS);
    return disk_filter(atlas, f, rc, radius, rot, SHADOW_TAPS);
#endif
#endif
}

/* Interleaved gradient noise (Jimenez 2014) as an angle: a per-pixel rotation that is
 * deterministic, so renders stay byte-identical. */
inline float pixel_rotation(const int x, const int y)
{
    const float t = 52.9829189f * (0.06711056f * (float)x + 0.00583715f * (float)y
                                   - f_floor(0.06711056f * (float)x + 0.00583715f * (float)y));
    return 6.28318531f * (t - f_floor(t));
}

#endif
