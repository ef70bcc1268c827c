/* lighting_scalar.h — lighting.h's shade_point, and shadow.h's receiver of a hard or PCF
 * lookup, written in scalar components: the same operations in the same order, so the same
 * bytes, with no value of a vector type and no loop a compiler cannot unroll.  shade.cl's
 * shade_pixels takes it (SCALAR_SHADING 1) to shade a run of samples in a loop the compiler
 * vectorises: PoCL's LLVM vectorises no code that holds a vector type (lighting.h's
 * float3s), so there the equation ran a sample an instruction; here it runs 8 an AVX2
 * instruction.
 *
 * Each expression keeps the shape of its vector twin in lighting.h and shadow.h (a * b + c
 * where it has that), so OpenCL's contraction of a multiply and an add into one rounding
 * happens in the same places and every result is the same to the bit
 * (tests/test_shading_lanes.py).  Branches become selects.  The pieces: s_light (a light's
 * direction and att * spot), s_light_terms (its ambient, diffuse and specular terms),
 * s_add_light (the terms added with a visibility), s_shade_point (the whole equation,
 * nothing shadowed), s_receiver (a shadowed light's receiver: map position, biased depth
 * and its slope, for shadow.h's grid_taps to read the map with).  Not covered (shade_pixels
 * keeps lighting.h there): the bilinear, disk and PCSS filters, a user pixel shader.
 *
 * Defines: lighting.h's, and SHININESS_WHOLE 1 where every material's exponent is a whole
 * number under 256 (only spec_pow's squarings then, not its exp2(s log2 x) as well);
 * SHADE_LANES (8), the lanes of a run */
#ifndef CLSHADE_LIGHTING_SCALAR_H
#define CLSHADE_LIGHTING_SCALAR_H
#include "lighting.h"

#if USER_PIXEL_SHADER
#error "SCALAR_SHADING takes no user pixel shader"
#endif
#if SHADOW_MASK && SHADOW_FILTER != SHADOW_HARD && SHADOW_FILTER != SHADOW_PCF
#error "SCALAR_SHADING takes shadow maps with the hard and PCF filters only"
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
#define LF_SHADOW 28
#define LIGHT_FLOATS 36
#define FF_MAP 16 /* ints */
#define FF_RANGE 20
#define FF_PLANE 24
#define MF_AMBIENT 0
#define MF_DIFFUSE 4
#define MF_SPECULAR 8
#define MF_EMISSION 12
#define MF_PARAMS 16

#ifndef SHADE_LANES
#define SHADE_LANES 8
#endif

#define S3_AT(p, k) s3((p)[k], (p)[(k) + 1], (p)[(k) + 2])

/* the material's colour at float k times tint, component by component (shade.cl's
 * tint_material) */
inline S3 s_tinted(__global const float *mat, const int k, const S3 tint)
{
    return s3(mat[k] * tint.x, mat[k + 1] * tint.y, mat[k + 2] * tint.z);
}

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

#if SHADOW_MASK
/* A row of a Mat4 (its floats at r) times (x, y, z, w): dot4's shape */
#define S_ROW(r, x, y, z, w) ((r)[0] * (x) + (r)[1] * (y) + (r)[2] * (z) + (r)[3] * (w))

/* shadow_visibility's receiver (shadow.h) for a one-face light l at P (normal N, L the unit
 * vector to the light) in face fc (its floats; fm its ints; ortho: its map.w, orthographic):
 * the map position rx, ry, the biased z_ndc rz and its slope per texel gx, gy -- the same
 * operations in the same order */
CLSHADE_ALWAYS_INLINE void s_receiver(__global const float *l, __global const float *fc,
                                      __global const int *fm, const int ortho, const S3 P,
                                      const S3 N, const S3 L, float *rx, float *ry, float *rz,
                                      float *gx, float *gy)
{
    const float mw = (float)fm[FF_MAP + 1], mh = (float)fm[FF_MAP + 2];
    const float n = fc[FF_RANGE], fa = fc[FF_RANGE + 1];
    const float w0 = S_ROW(fc + 12, P.x, P.y, P.z, 1.0f);
    const float texel = fc[FF_RANGE + 2] * (ortho ? 1.0f : w0);
    const float ndl = f_clamp(s3_dot(N, L), 0.0f, 1.0f);
    const float tan_t = f_fmin(f_sqrt(1.0f - ndl * ndl) / f_fmax(ndl, 1e-4f), 10.0f);
    const float k = l[LF_SHADOW + 2] * texel;
    const S3 Q = s3(P.x + N.x * k, P.y + N.y * k, P.z + N.z * k); /* along the normal */
    const float cx = S_ROW(fc, Q.x, Q.y, Q.z, 1.0f), cy = S_ROW(fc + 4, Q.x, Q.y, Q.z, 1.0f);
    const float cz = S_ROW(fc + 8, Q.x, Q.y, Q.z, 1.0f);
    const float cw = S_ROW(fc + 12, Q.x, Q.y, Q.z, 1.0f);
    *rx = (cx / cw * 0.5f + 0.5f) * mw;
    *ry = (0.5f - cy / cw * 0.5f) * mh;
    const float qz = ortho ? sm_linear_of(n, fa, ortho, cz) : cw;
    const float d = qz - texel * (l[LF_SHADOW] + l[LF_SHADOW + 1] * tan_t); /* biased */
    *rz = sm_ndc_of(n, fa, ortho, d);
    float ggx = 0.0f, ggy = 0.0f;
#if SHADOW_FILTER != SHADOW_HARD
    /* the receiver's plane through Q in the face's clip space (shadow.h) */
    const float pw = -s3_dot(N, Q);
    const float px = S_ROW(fc + FF_PLANE, N.x, N.y, N.z, pw);
    const float py = S_ROW(fc + FF_PLANE + 4, N.x, N.y, N.z, pw);
    const float pz = S_ROW(fc + FF_PLANE + 8, N.x, N.y, N.z, pw);
    const float ux = -2.0f * px / mw / pz, uy = 2.0f * py / mh / pz;
    const float gl = f_sqrt(ux * ux + uy * uy);
    const float cap = 10.0f * texel * f_fabs(sm_ndc_slope_of(n, fa, ortho, d));
    const bool plane = f_fabs(pz) > 1e-30f;
    ggx = plane ? (gl > cap ? ux * (cap / gl) : ux) : 0.0f;
    ggy = plane ? (gl > cap ? uy * (cap / gl) : uy) : 0.0f;
#endif
    *gx = ggx;
    *gy = ggy;
}
#endif

/* One light's terms at a sample, shade_point's: its att * spot factor, N.L, its ambient
 * term t and its diffuse and specular term lit, before any visibility */
typedef struct {
    float factor, ndl, tx, ty, tz, lx, ly, lz;
} LightTerms;
#define TERM_FLOATS 8

/* light l's terms, its att * spot factor and unit vector L found (s_light), at a point
 * with unit normal N and unit vector to the eye V, for the material at mat (its floats)
 * with its ambient and diffuse colours times tint (VERTEX_TINT's colour; 1, 1, 1 without,
 * which the compiler folds away) */
CLSHADE_ALWAYS_INLINE LightTerms s_terms(const float factor, const S3 L0,
                                         __global const float *l, const S3 N, const S3 V,
                                         __global const float *mat, const S3 tint)
{
    const S3 *L = &L0;
    const S3 ma = s_tinted(mat, MF_AMBIENT, tint), md = s_tinted(mat, MF_DIFFUSE, tint);
    const S3 ms = S3_AT(mat, MF_SPECULAR);
    const float s = mat[MF_PARAMS];
    LightTerms t;
    t.factor = factor;
    const float ndl = s3_dot(N, *L);
    t.ndl = ndl;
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
        const S3 hv = s3(L->x + V.x, L->y + V.y, L->z + V.z);
        const float hl = f_sqrt(s3_dot(hv, hv));
        const float rv = s3_dot(N, s3(hv.x / hl, hv.y / hl, hv.z / hl));
#else
        const S3 R = s3(2.0f * ndl * N.x - L->x, 2.0f * ndl * N.y - L->y,
                        2.0f * ndl * N.z - L->z);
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
    t.tx = tx;
    t.ty = ty;
    t.tz = tz;
    t.lx = lx;
    t.ly = ly;
    t.lz = lz;
    return t;
}

/* light l (of kind) at P: s_light, then s_terms; L: the unit vector to the light */
CLSHADE_ALWAYS_INLINE LightTerms s_light_terms(const int kind, __global const float *l,
                                               const S3 P, const S3 N, const S3 V,
                                               __global const float *mat, const S3 tint,
                                               S3 *L)
{
    const float factor = s_light(kind, l, P, N, L);
    return s_terms(factor, *L, l, N, V, mat, tint);
}

/* shade_point's colour before any light: emission and ambient (or 0) */
CLSHADE_ALWAYS_INLINE S3 s_base(__global const float *mat, const float4 global_ambient,
                                const S3 tint)
{
    float cx = 0.0f, cy = 0.0f, cz = 0.0f;
#if TERMS & TERM_AMBIENT
    const S3 ma = s_tinted(mat, MF_AMBIENT, tint), me = S3_AT(mat, MF_EMISSION);
    cx += me.x + ma.x * global_ambient.x;
    cy += me.y + ma.y * global_ambient.y;
    cz += me.z + ma.z * global_ambient.z;
#endif
    return s3(cx, cy, cz);
}

/* the unit vector to the eye (at the origin) from P */
CLSHADE_ALWAYS_INLINE S3 s_view(const S3 P)
{
    const float vl = f_sqrt(P.x * P.x + P.y * P.y + P.z * P.z);
    return s3(-P.x / vl, -P.y / vl, -P.z / vl);
}

/* the colour c so far (or, with SHADOW_ONLY, the visibilities' sum in c.x) after a light
 * with terms t and visibility v, as shade_point adds it */
CLSHADE_ALWAYS_INLINE void s_add_light(S3 *c, const LightTerms t, const float v)
{
#if SHADOW_ONLY
    c->x += t.ndl > 0.0f ? v : 0.0f; /* a face turned away is in its own shadow */
#else
    const float nx = c->x + t.factor * (t.tx + v * t.lx);
    const float ny = c->y + t.factor * (t.ty + v * t.ly);
    const float nz = c->z + t.factor * (t.tz + v * t.lz);
    c->x = t.factor <= 0.0f ? c->x : nx;
    c->y = t.factor <= 0.0f ? c->y : ny;
    c->z = t.factor <= 0.0f ? c->z : nz;
#endif
}

/* shade_point's result from the colour after every light: clamped (SHADOW_ONLY: the mean
 * visibility, grey) */
CLSHADE_ALWAYS_INLINE S3 s_finish(const S3 c)
{
#if SHADOW_ONLY
    const float g = NUM_LIGHTS > 0 ? c.x / (float)NUM_LIGHTS : 1.0f;
    return s3(g, g, g);
#else
    return s3(f_clamp(c.x, 0.0f, 1.0f), f_clamp(c.y, 0.0f, 1.0f), f_clamp(c.z, 0.0f, 1.0f));
#endif
}

/* the colour so far, before any light: shade_point's (SHADOW_ONLY: no visibility yet) */
CLSHADE_ALWAYS_INLINE S3 s_start(__global const float *mat, const float4 global_ambient,
                                 const S3 tint)
{
#if SHADOW_ONLY
    return s3(0.0f, 0.0f, 0.0f);
#else
    return s_base(mat, global_ambient, tint);
#endif
}

/* shade_point of lighting.h at P with unit normal N for the material at mat (its floats;
 * its ambient and diffuse colours times tint), no light shadowed: the clamped colour */
CLSHADE_ALWAYS_INLINE S3 s_shade_point(const S3 P, const S3 N, __global const float *mat,
                                       __global const float *lights,
                                       const float4 global_ambient, const S3 tint)
{
    S3 c = s_start(mat, global_ambient, tint);
    const S3 V = s_view(P);
#pragma unroll
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        S3 L;
        s_add_light(&c, s_light_terms(LIGHT_KIND(i), lights + LIGHT_FLOATS * i, P, N, V, mat,
                                      tint, &L), 1.0f);
    }
    return s_finish(c);
}

#endif
