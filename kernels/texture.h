/* texture.h — texture lookup: wrap modes, nearest, bilinear, trilinear and anisotropic
 * filtering over mip levels packed into one buffer, and the level of detail from
 * screen-space derivatives of the texture coordinates.
 *
 * Storage.  Every texture of a frame lives in three buffers:
 *   texels   float4[]      linear RGBA, level after level, texture after texture, each level
 *                          row-major with row 0 the top of the image
 *   levels   int4[]        one per mip level: x first texel in texels, y width, z height,
 *                          w LEVEL_POW2_X | LEVEL_POW2_Y where the width / height is a
 *                          power of two (wrapped by a mask instead of a division)
 *   tex      int4[]        one per texture: x its first record in levels, y its level count
 *                          (level l is half the size of level l - 1, rounded down, at least 1)
 * Coordinates follow OpenGL: (u, v) = (0, 0) is the bottom-left corner of the image, and the
 * centre of texel (i, j) of a w x h level is at u = (i + 0.5) / w, v = 1 - (j + 0.5) / h.
 *
 * Filters (TEXTURE_FILTER; GL's names in brackets):
 *   FILTER_NEAREST       the texel of level 0 under the point [GL_NEAREST]: no mip levels;
 *                        exact on magnified textures, shimmering where they are minified
 *   FILTER_BILINEAR      bilinear in the mip level nearest the level of detail
 *                        [GL_LINEAR_MIPMAP_NEAREST]
 *   FILTER_TRILINEAR     bilinear in the two levels about the level of detail, blended
 *                        [GL_LINEAR_MIPMAP_LINEAR]
 *   FILTER_ANISOTROPIC   up to TEXTURE_ANISO trilinear probes along the footprint's long axis,
 *                        each at the level of the long axis / the probe count (the reference
 *                        method of EXT_texture_filter_anisotropic); a magnified texture (the
 *                        footprint under a texel) is bilinear in level 0, as with the others
 * The level of detail is log2 of the footprint: the longer of the two screen-space
 * derivatives of (u w, v h) of level 0, one sample to the right and one down.
 *
 * Functions
 *   wrap_index(i, n, pow2, mode)                   texel index i wrapped into [0, n)
 *   texel_at(levels, texels, lvl, x, y, wrap)      one texel of level record lvl
 *   sample_nearest(...), sample_bilinear(...)      in one level
 *   sample_texture(tex, levels, texels, t, uv, dx, dy, wrap)
 *                                                  texture t at uv, with derivatives dx, dy
 *                                                  (uv per sample right, per sample down),
 *                                                  filtered by TEXTURE_FILTER
 * Defines: TEXTURE_FILTER (FILTER_*; default FILTER_TRILINEAR), TEXTURE_ANISO (probes,
 * 1 .. 16; default 8).
 */
#ifndef CLSHADE_TEXTURE_H
#define CLSHADE_TEXTURE_H
#include "clshade.h"

#define WRAP_REPEAT 0
#define WRAP_CLAMP 1
#define WRAP_MIRROR 2

#define FILTER_NEAREST 0
#define FILTER_BILINEAR 1
#define FILTER_TRILINEAR 2
#define FILTER_ANISOTROPIC 3

/* level record (levels[].w) flag bits */
#define LEVEL_POW2_X 1
#define LEVEL_POW2_Y 2

/* ObjectMaps.maps.w flag bits */
#define MAPS_ALPHA_MASK 1

#ifndef TEXTURE_FILTER
#define TEXTURE_FILTER FILTER_TRILINEAR
#endif
#ifndef TEXTURE_ANISO
#define TEXTURE_ANISO 8
#endif

/* An object's texture maps.  64 bytes. */
typedef struct {
    int4 maps;      /* x: base-colour texture (multiplies ambient and diffuse), y: specular,
                       z: emission (indices into tex[], -1: none); w: MAPS_* flags */
    int4 sampler;   /* x: wrap mode along u, y: along v (WRAP_*); zw reserved */
    float4 uv;      /* the coordinates looked up: uv * xy + zw */
    float4 alpha;   /* x: alpha cutoff of the mask (MAPS_ALPHA_MASK); yzw reserved */
} ObjectMaps;

inline int wrap_index(const int i, const int n, const bool pow2, const int mode)
{
    if (mode == WRAP_CLAMP)
        return i < 0 ? 0 : (i >= n ? n - 1 : i);
    const int p = (mode == WRAP_MIRROR) ? 2 * n : n;
    int m;
    if (pow2) {  /* a power of two (most textures; the level record says): a mask */
        m = i & (p - 1);
    } else {
        /* i mod p by float division: vector units have no integer division, and
         * |i| < 2^24 keeps the quotient exact to within one, which the next line corrects */
        m = i - (int)f_floor((float)i / (float)p) * p;
        m = m < 0 ? m + p : (m >= p ? m - p : m);
    }
    if (mode == WRAP_MIRROR)
        return m < n ? m : p - 1 - m;
    return m;
}

/* the floor of x as an int, kept within +-2^24 (repeat and mirror are periodic there;
 * clamp clamps) and 0 for NaN */
inline int floor_index(const float x)
{
    const float f = f_floor(f_clamp(x, -16777216.0f, 16777216.0f));
    return (f == f) ? (int)f : 0;
}

inline float4 texel_at(__global const int4 *levels, __global const float4 *texels,
                       const int lvl, const int x, const int y, const int2 wrap)
{
    const int4 L = levels[lvl];
    return texels[L.x + wrap_index(y, L.z, L.w & LEVEL_POW2_Y, wrap.y) * L.y
                  + wrap_index(x, L.y, L.w & LEVEL_POW2_X, wrap.x)];
}

inline float4 sample_nearest(__global const int4 *levels, __global const float4 *texels,
                             const int lvl, const float2 uv, const int2 wrap)
{
    const int4 L = levels[lvl];
    return texel_at(levels, texels, lvl, floor_index(uv.x * (float)L.y),
                    floor_index((1.0f - uv.y) * (float)L.z), wrap);
}

inline float4 sample_bilinear(__global const int4 *levels, __global const float4 *texels,
                              const int lvl, const float2 uv, const int2 wrap)
{
    const int4 L = levels[lvl];
    const float s = uv.x * (float)L.y - 0.5f, t = (1.0f - uv.y) * (float)L.z - 0.5f;
    const int x0 = floor_index(s), y0 = floor_index(t);
    const float fx = f_clamp(s - (float)x0, 0.0f, 1.0f), fy = f_clamp(t - (float)y0, 0.0f, 1.0f);
    /* the two columns and two rows, each wrapped once */
    const bool px = L.w & LEVEL_POW2_X, py = L.w & LEVEL_POW2_Y;
    const int c0 = wrap_index(x0, L.y, px, wrap.x), c1 = wrap_index(x0 + 1, L.y, px, wrap.x);
    const int r0 = L.x + wrap_index(y0, L.z, py, wrap.y) * L.y;
    const int r1 = L.x + wrap_index(y0 + 1, L.z, py, wrap.y) * L.y;
    const float4 a = texels[r0 + c0], b = texels[r0 + c1];
    const float4 c = texels[r1 + c0], d = texels[r1 + c1];
    return (a * (1.0f - fx) + b * fx) * (1.0f - fy) + (c * (1.0f - fx) + d * fx) * fy;
}

/* trilinear at level of detail lod in [0, nlev - 1] */
inline float4 sample_trilinear(__global const int4 *levels, __global const float4 *texels,
                               const int first, const int nlev, const float lod,
                               const float2 uv, const int2 wrap)
{
    const int l0 = (int)lod;
    const int l1 = l0 + 1 < nlev ? l0 + 1 : l0;
    const float f = lod - (float)l0;
    const float4 a = sample_bilinear(levels, texels, first + l0, uv, wrap);
    if (f <= 0.0f || l1 == l0)
        return a;
    return a + (sample_bilinear(levels, texels, first + l1, uv, wrap) - a) * f;
}

inline float4 sample_texture(__global const int4 *tex, __global const int4 *levels,
                             __global const float4 *texels, const int t, const float2 uv,
                             const float2 dx, const float2 dy, const int2 wrap)
{
    const int4 T = tex[t];
    const int first = T.x, nlev = T.y;
#if TEXTURE_FILTER == FILTER_NEAREST
    return sample_nearest(levels, texels, first, uv, wrap);
#else
    const int4 L = levels[first];
    const float2 size = (float2)((float)L.y, (float)L.z);
    const float2 px = dx * size, py = dy * size;  /* the footprint in level-0 texels */
    const float lx = length2(px), ly = length2(py);
    const float top = (float)(nlev - 1);
#if TEXTURE_FILTER == FILTER_ANISOTROPIC
    const float major = f_fmax(lx, ly), minor = f_fmin(lx, ly);
    if (!(major > 1.0f))  /* magnified (or no footprint): the magnification filter */
        return sample_bilinear(levels, texels, first, uv, wrap);
    /* (a hundredth off the ratio, so that a square footprint's rounding takes one probe) */
    float n = (minor > 0.0f) ? -f_floor(0.01f - major / minor) : (float)TEXTURE_ANISO;
    n = (n == n) ? f_clamp(n, 1.0f, (float)TEXTURE_ANISO) : 1.0f;
    const float rho = major / n;
    const float lod = (rho > 1.0f && rho < INFINITY) ? f_fmin(f_log2(rho), top)
                                                     : (rho >= INFINITY ? top : 0.0f);
    const float2 axis = (lx >= ly) ? dx : dy;  /* the long axis, in uv per sample */
    const int probes = (int)n;
    float4 sum = (float4)(0.0f);
    for (int k = 0; k < probes; ++k) {
        const float at = ((float)k + 0.5f) / n - 0.5f;
        sum += sample_trilinear(levels, texels, first, nlev, lod, uv + axis * at, wrap);
    }
    return sum / n;
#else
    const float rho = f_fmax(lx, ly);
    const float lod = (rho > 1.0f && rho < INFINITY) ? f_fmin(f_log2(rho), top)
                                               : (rho >= INFINITY ? top : 0.0f);
#if TEXTURE_FILTER == FILTER_BILINEAR
    return sample_bilinear(levels, texels, first + (int)(lod + 0.5f), uv, wrap);
#else
    return sample_trilinear(levels, texels, first, nlev, lod, uv, wrap);
#endif
#endif
#endif
}

#endif
