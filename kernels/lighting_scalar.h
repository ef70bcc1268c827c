/* lighting_scalar.h — lighting.h's shade_point for frames without shadow maps, written in
 * scalar components: the same operations in the same order, so the same bytes, with no value
 * of a vector type and no loop a compiler cannot unroll.  shade.cl's shade_pixels takes it
 * (SCALAR_SHADING 1) to shade a run of samples in a loop the compiler vectorises: PoCL's
 * LLVM vectorises no code that holds a vector type (lighting.h's float3s), so there the
 * equation ran a sample an instruction; here it runs 8 an AVX2 instruction.
 *
 * Each expression keeps the shape of its vector twin in lighting.h (a * b + c where it has
 * that), so OpenCL's contraction of a multiply and an add into one rounding happens in the
 * same places and every result is the same to the bit (tests/test_shading_lanes.py).
 * Branches become selects.  Not covered (shade_pixels keeps lighting.h there): shadow maps
 * (SHADOW_MASK), a user pixel shader, vertex colours or texels (VERTEX_TINT).
 *
 * Defines: lighting.h's, and SHININESS_WHOLE 1 where every material's exponent is a whole
 * number under 256 (only spec_pow's squarings then, not its exp2(s log2 x) as well).
 */
#ifndef CLSHADE_LIGHTING_SCALAR_H
#define CLSHADE_LIGHTING_SCALAR_H
#include "lighting.h"

#if USER_PIXEL_SHADER || SHADOW_MASK
#error "SCALAR_SHADING takes no user pixel shader and no shadow maps"
#endif

typedef struct {
    float x, y, z;
} S3;

inline S3 s3(const float x, const float y, const float z)
{
    S3 v = {x, y, z};
    return v;
}
inline float s3_dot(const S3 a, const S3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/* float offsets in the structs of clshade.h */
#define LF_POSITION 0
#define LF_DIRECTION 4
#define LF_AMBIENT 8
#define LF_DIFFUSE 12
#define LF_SPECULAR 16
#define LF_ATTENUATION 20
#define LF_SPOT 24
#define LIGHT_FLOATS 36
#define MF_AMBIENT 0
#define MF_DIFFUSE 4
#define MF_SPECULAR 8
#define MF_EMISSION 12
#define MF_PARAMS 16

#define S3_AT(p, k) s3((p)[k], (p)[(k) + 1], (p)[(k) + 2])

/* spec_pow without its loop: the set bits of a whole exponent below 256 in a fixed eight
 * steps (multiplying by 1 where a bit is clear leaves the product as the loop leaves it) */
CLSHADE_ALWAYS_INLINE float s_spec_pow(const float x, const float s)
{
    const int k = (int)s;
    const int e = k > 0 ? k : 0;
    float r = 1.0f, b = x;
#pragma unroll
    for (int j = 0; j < 8; ++j, b *= b)
        r = ((e >> j) & 1) ? r * b : r;
#if SHININESS_WHOLE
    const float p = r; /* every material's exponent whole and under 256 */
#else
    const float p = ((float)k == s && k < 256) ? r : f_exp2(s * f_log2(x));
#endif
    return !(x > 0.0f) ? (s == 0.0f ? 1.0f : 0.0f) : p;
}

/* light l's unit vector L at P (normal N) and its att * spot factor: shade_point's own */
CLSHADE_ALWAYS_INLINE float s_light(const int kind, __global const float *l, const S3 P,
                                    const S3 N, S3 *L)
{
    float factor = 1.0f;
    if (kind == LIGHT_DIRECTIONAL) {
        *L = s3(-l[LF_DIRECTION], -l[LF_DIRECTION + 1], -l[LF_DIRECTION + 2]);
    } else {
        const S3 to = s3(l[LF_POSITION] - P.x, l[LF_POSITION + 1] - P.y,
                         l[LF_POSITION + 2] - P.z);
        const float d = f_sqrt(s3_dot(to, to));
        L->x = (d > 0.0f) ? to.x / d : N.x;
        L->y = (d > 0.0f) ? to.y / d : N.y;
        L->z = (d > 0.0f) ? to.z / d : N.z;
        const float den = l[LF_ATTENUATION]
                          + (l[LF_ATTENUATION + 1] + l[LF_ATTENUATION + 2] * d) * d;
        factor = 1.0f / f_fmax(den, 1e-30f);
        if (kind == LIGHT_SPOT) {
            const float cos_a = -L->x * l[LF_DIRECTION] + -L->y * l[LF_DIRECTION + 1]
                                + -L->z * l[LF_DIRECTION + 2];
            const float ci = l[LF_SPOT], co = l[LF_SPOT + 1];
            factor *= (ci > co) ? f_clamp((cos_a - co) / (ci - co), 0.0f, 1.0f)
                                : (cos_a >= co ? 1.0f : 0.0f);
        }
    }
    return factor;
}

/* shade_point of lighting.h at P with unit normal N for the material at mat (its floats);
 * the clamped colour in *out */
CLSHADE_ALWAYS_INLINE void s_shade_point(const S3 P, const S3 N, __global const float *mat,
                                         __global const float *lights,
                                         const float4 global_ambient, S3 *out)
{
    const float gax = global_ambient.x, gay = global_ambient.y, gaz = global_ambient.z;
    const S3 ma = S3_AT(mat, MF_AMBIENT), md = S3_AT(mat, MF_DIFFUSE);
    const S3 ms = S3_AT(mat, MF_SPECULAR), me = S3_AT(mat, MF_EMISSION);
    const float s = mat[MF_PARAMS];
    float cx = 0.0f, cy = 0.0f, cz = 0.0f;
#if SHADOW_ONLY
    float vis_sum = 0.0f;
#endif
#if TERMS & TERM_AMBIENT
    cx += me.x + ma.x * gax;
    cy += me.y + ma.y * gay;
    cz += me.z + ma.z * gaz;
#endif
    const float vl = f_sqrt(P.x * P.x + P.y * P.y + P.z * P.z);
    const S3 V = s3(-P.x / vl, -P.y / vl, -P.z / vl);
#pragma unroll
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        __global const float *l = lights + LIGHT_FLOATS * i;
        S3 L;
        const float factor = s_light(LIGHT_KIND(i), l, P, N, &L);
        const float ndl = s3_dot(N, L);
#if SHADOW_ONLY
        vis_sum += ndl > 0.0f ? 1.0f : 0.0f; /* no shadow maps: every light's visibility 1 */
#else
        float tx = 0.0f, ty = 0.0f, tz = 0.0f;
#if TERMS & TERM_AMBIENT
        tx += ma.x * l[LF_AMBIENT];
        ty += ma.y * l[LF_AMBIENT + 1];
        tz += ma.z * l[LF_AMBIENT + 2];
#endif
        float lx = 0.0f, ly = 0.0f, lz = 0.0f;
#if TERMS & TERM_DIFFUSE
        lx += f_fmax(ndl, 0.0f) * md.x * l[LF_DIFFUSE];
        ly += f_fmax(ndl, 0.0f) * md.y * l[LF_DIFFUSE + 1];
        lz += f_fmax(ndl, 0.0f) * md.z * l[LF_DIFFUSE + 2];
#endif
#if TERMS & TERM_SPECULAR
        {
#if SPECULAR_MODEL == SPECULAR_BLINN
            const S3 hv = s3(L.x + V.x, L.y + V.y, L.z + V.z);
            const float hl = f_sqrt(s3_dot(hv, hv));
            const float rv = s3_dot(N, s3(hv.x / hl, hv.y / hl, hv.z / hl));
#else
            const S3 R = s3(2.0f * ndl * N.x - L.x, 2.0f * ndl * N.y - L.y,
                            2.0f * ndl * N.z - L.z);
            const float rv = s3_dot(R, V);
#endif
            const float sp = s_spec_pow(rv, s);
            const float sx = lx + sp * ms.x * l[LF_SPECULAR];
            const float sy = ly + sp * ms.y * l[LF_SPECULAR + 1];
            const float sz = lz + sp * ms.z * l[LF_SPECULAR + 2];
            lx = ndl > 0.0f ? sx : lx;
            ly = ndl > 0.0f ? sy : ly;
            lz = ndl > 0.0f ? sz : lz;
        }
#endif
        const float vis = 1.0f;
        const float nx = cx + factor * (tx + vis * lx);
        const float ny = cy + factor * (ty + vis * ly);
        const float nz = cz + factor * (tz + vis * lz);
        cx = factor <= 0.0f ? cx : nx;
        cy = factor <= 0.0f ? cy : ny;
        cz = factor <= 0.0f ? cz : nz;
#endif
    }
#if SHADOW_ONLY
    const float g = NUM_LIGHTS > 0 ? vis_sum / (float)NUM_LIGHTS : 1.0f;
    *out = s3(g, g, g);
#else
    *out = s3(f_clamp(cx, 0.0f, 1.0f), f_clamp(cy, 0.0f, 1.0f), f_clamp(cz, 0.0f, 1.0f));
#endif
}

#endif
