/* lighting.h — the Phong reflection model of the thesis (eq. 2.0-2.4), as one function.
 *
 * With N the unit normal, L the unit vector to the light, V the unit vector to the eye and
 * R = reflect(-L, N), all in eye space (the eye is at the origin):
 *
 *   colour = m_e + m_a*A + sum_lights att*spot*( m_a*l_a + max(N.L, 0)*m_d*l_d
 *                                               + [N.L > 0]*max(R.V, 0)^s*m_s*l_s )
 *
 * att = 1/(k_c + k_l*d + k_q*d^2) for point and spot lights (1 for directional ones), and
 * spot = clamp((cos(alpha) - cos(outer))/(cos(inner) - cos(outer)), 0, 1), alpha the angle
 * between the spot axis and the direction from the light to the point ("as in DirectX",
 * linear in the cosine; a step when inner == outer).  SPECULAR_MODEL 1 (Blinn-Phong) uses
 * max(N.H, 0)^s with H = normalize(L + V) instead of R.V.  The result is clamped to [0, 1].
 *
 * Defines (the scene specialises the kernels; clshade/passes/lighting.py sets them)
 *   NUM_LIGHTS      number of lights (0..32)
 *   LIGHT_KINDS     2 bits per light, light i in bits 2i..2i+1: LIGHT_DIRECTIONAL/POINT/SPOT
 *   TERMS           bit 0: emission and ambient terms, bit 1: diffuse, bit 2: specular
 *   SPECULAR_MODEL  0: Phong (R.V), 1: Blinn-Phong (N.H)
 *   SHADOW_MASK     bit i set: light i casts shadows (shadow.h; its diffuse and specular
 *                   terms are multiplied by its visibility, its ambient term is not)
 *   SHADOW_ONLY     1: the colour is the mean visibility of the lights instead (grey), for
 *                   looking at shadows alone (the thesis's Fig. 20a); a surface facing
 *                   away from a light (N.L <= 0) counts as shadowed from it
 *   SHADOW_FILTER, SHADOW_TAPS, SHADOW_RADIUS   see shadow.h
 *   SHININESS_WHOLE 1: every material's exponent is a whole number under 256 (spec_pow
 *                   then squares, and never takes exp2(s log2 x))
 *   USER_PIXEL_SHADER  1: the scene's pixel shader file (docs/shaders.md) is compiled in at
 *                   the @user marker below and its pixel_shader() replaces the equation
 *
 * For user shaders: light_at() and light_visibility() are one light's geometry and shadow,
 * with its kind read at run time from Light.kind.x.
 */
#ifndef CLSHADE_LIGHTING_H
#define CLSHADE_LIGHTING_H
#include "clshade.h"

#ifndef NUM_LIGHTS
#define NUM_LIGHTS 0
#endif
#ifndef LIGHT_KINDS
#define LIGHT_KINDS 0UL
#endif
#ifndef TERMS
#define TERMS 7
#endif
#define SPECULAR_PHONG 0
#define SPECULAR_BLINN 1
#ifndef SPECULAR_MODEL
#define SPECULAR_MODEL 0
#endif

#ifndef SHADOW_MASK
#define SHADOW_MASK 0UL
#endif
#ifndef SHADOW_ONLY
#define SHADOW_ONLY 0
#endif
#ifndef USER_PIXEL_SHADER
#define USER_PIXEL_SHADER 0
#endif
#ifndef SHININESS_WHOLE
#define SHININESS_WHOLE 0
#endif

#if SHADOW_MASK
#include "shadow.h"
#endif

#define TERM_AMBIENT 1
#define TERM_DIFFUSE 2
#define TERM_SPECULAR 4
#define LIGHT_KIND(i) ((int)(((ulong)(LIGHT_KINDS) >> (2 * (i))) & 3UL))

/* max(x, 0)^s.  exp2(s*log2(x)) rather than pow(): pow's special cases made the whole shading
 * kernel 5x slower on PoCL, and for x in (0, 1] the two agree to a few ulp; clshade.h's
 * inline f_exp2/f_log2 rather than the builtins, which may be calls (2.3 ms of a 640x360
 * frame's shading on PoCL); whole exponents by squaring, cheaper still (0.6 ms there).
 * 0^0 = 1 as pow. */
CLSHADE_ALWAYS_INLINE float spec_pow(const float x, const float s)
{
    if (!(x > 0.0f))
        return s == 0.0f ? 1.0f : 0.0f;
    /* whole exponents below 256 (as shininess mostly is) by repeated squaring: a few
     * multiplies, within a few ulp of the exact power */
    const int k = (int)s;
    if (SHININESS_WHOLE || ((float)k == s && k < 256)) {
        float r = 1.0f, b = x;
        for (int e = k; e > 0; e >>= 1, b *= b)
            if (e & 1)
                r *= b;
        return r;
    }
    return f_exp2(s * f_log2(x));
}

/* Light l at eye-space point P with unit normal N: writes the unit vector to the light to *L
 * and returns att * spot (1 for a directional light). */
inline float light_at(const Light l, const float3 P, const float3 N, float3 *L)
{
    if (l.kind.x == LIGHT_DIRECTIONAL) {
        *L = -l.direction.xyz;
        return 1.0f;
    }
    const float3 to = l.position.xyz - P;
    const float d = length3(to);
    *L = (d > 0.0f) ? to / d : N;
    const float den = l.attenuation.x + (l.attenuation.y + l.attenuation.z * d) * d;
    float factor = 1.0f / f_fmax(den, 1e-30f);
    if (l.kind.x == LIGHT_SPOT) {
        const float cos_a = dot3(-*L, l.direction.xyz);
        const float ci = l.spot.x, co = l.spot.y;
        factor *= (ci > co) ? f_clamp((cos_a - co) / (ci - co), 0.0f, 1.0f)
                            : (cos_a >= co ? 1.0f : 0.0f);
    }
    return factor;
}

/* Visibility (0 .. 1) of light i from P, if it casts shadows and material m receives them;
 * 1 otherwise.  faces, atlas, rot: as shade_point receives them. */
inline float light_visibility(const int i, const Light l, const Material m, const float3 P,
                              const float3 N, const float3 L, __global const ShadowFace *faces,
                              __global const float *atlas, const float rot)
{
#if SHADOW_MASK
    if ((((ulong)(SHADOW_MASK) >> i) & 1UL) && m.params.y > 0.5f && dot3(N, L) > 0.0f)
        return shadow_visibility(P, N, L, l, faces, atlas, rot);
#endif
    return 1.0f;
}

#if USER_PIXEL_SHADER
/* @user: pixel_shader */
#endif

CLSHADE_ALWAYS_INLINE float3 shade_point(const float3 P, const float3 N, const Material m,
                                         __global const Light *lights,
                                         const float3 global_ambient,
                                         __global const ShadowFace *faces,
                                         __global const float *atlas, const float rot)
{
#if USER_PIXEL_SHADER && !SHADOW_ONLY
    return clamp(pixel_shader(P, N, m, lights, NUM_LIGHTS, global_ambient, faces, atlas, rot),
                 0.0f, 1.0f);
#endif
    float3 c = (float3)(0.0f);
#if SHADOW_ONLY
    float vis_sum = 0.0f;
#endif
#if TERMS & TERM_AMBIENT
    c += m.emission.xyz + m.ambient.xyz * global_ambient;
#endif
    const float3 V = normalize3(-P);
    const float s = m.params.x;
#pragma unroll
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        const int kind = LIGHT_KIND(i);
        const Light l = lights[i];
        float3 L;
        float factor = 1.0f;
        /* excerpt: phong-light */
        if (kind == LIGHT_DIRECTIONAL) {
            L = -l.direction.xyz;
        } else {
            const float3 to = l.position.xyz - P;
            const float d = length3(to);
            /* a light exactly at the surface lights it head-on */
            L = (d > 0.0f) ? to / d : N;
            const float den = l.attenuation.x + (l.attenuation.y + l.attenuation.z * d) * d;
            factor = 1.0f / f_fmax(den, 1e-30f);
            if (kind == LIGHT_SPOT) {
                const float cos_a = dot3(-L, l.direction.xyz);
                const float ci = l.spot.x, co = l.spot.y;
                factor *= (ci > co) ? f_clamp((cos_a - co) / (ci - co), 0.0f, 1.0f)
                                    : (cos_a >= co ? 1.0f : 0.0f);
            }
        }
        const float ndl = dot3(N, L);
        float vis = 1.0f;
#if SHADOW_MASK
        /* visibility scales only the diffuse and specular terms, which are zero where the
         * surface faces away or the spot's cone ends: no map lookup there */
        if (((ulong)(SHADOW_MASK) >> i) & 1UL)
            if (m.params.y > 0.5f && ndl > 0.0f && (SHADOW_ONLY || factor > 0.0f))
                vis = shadow_visibility(P, N, L, l, faces, atlas, rot);
#endif
#if SHADOW_ONLY
        vis_sum += ndl > 0.0f ? vis : 0.0f; /* a face turned away is in its own shadow */
        continue;
#endif
        if (factor <= 0.0f)
            continue;
        float3 t = (float3)(0.0f);
#if TERMS & TERM_AMBIENT
        t += m.ambient.xyz * l.ambient.xyz;
#endif
        float3 lit = (float3)(0.0f);
#if TERMS & TERM_DIFFUSE
        lit += f_fmax(ndl, 0.0f) * m.diffuse.xyz * l.diffuse.xyz;
#endif
#if TERMS & TERM_SPECULAR
        if (ndl > 0.0f) {
#if SPECULAR_MODEL == SPECULAR_BLINN
            const float rv = dot3(N, normalize3(L + V));
#else
            const float3 R = 2.0f * ndl * N - L; /* reflect(-L, N) */
            const float rv = dot3(R, V);
#endif
            lit += spec_pow(rv, s) * m.specular.xyz * l.specular.xyz;
        }
#endif
        c += factor * (t + vis * lit);
        /* end excerpt */
    }
#if SHADOW_ONLY
    return (float3)(NUM_LIGHTS > 0 ? vis_sum / (float)NUM_LIGHTS : 1.0f);
#else
    return f_clamp3(c, 0.0f, 1.0f);
#endif
}

#endif
