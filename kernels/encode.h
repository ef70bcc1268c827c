/* encode.h — a linear colour to the output's 8-bit (and float) rgb: the last step of
 * resolve (resolve.cl) and of shade_visible (shade.cl).
 */
#ifndef CLSHADE_ENCODE_H
#define CLSHADE_ENCODE_H
#include "clshade.h"

/* the sRGB transfer function (IEC 61966-2-1); c^(1/2.4) by clshade.h's inline exp2/log2
 * (pow may be a call) */
inline float srgb_encode(const float c)
{
    return (c <= 0.0031308f) ? 12.92f * c : 1.055f * f_exp2(f_log2(c) / 2.4f) - 0.055f;
}

/* c (linear, any range) encoded (sRGB if srgb), clamped to [0, 1]: the output's value */
CLSHADE_ALWAYS_INLINE float3 encode_rgb(float3 c, const int srgb)
{
    if (srgb)
        c = (float3)(srgb_encode(c.x), srgb_encode(c.y), srgb_encode(c.z));
    return f_clamp3(c, 0.0f, 1.0f);
}

/* round(255 c) of an encoded c into pixel i of packed rgb: vstore3 and
 * convert_uchar3_sat_rte written out (c is in [0, 1]; rint rounds halves to even) */
inline void store_rgb8(const float3 c, const int i, __global uchar *out)
{
    out[3 * i] = (uchar)f_rint(c.x * 255.0f);
    out[3 * i + 1] = (uchar)f_rint(c.y * 255.0f);
    out[3 * i + 2] = (uchar)f_rint(c.z * 255.0f);
}

#endif
