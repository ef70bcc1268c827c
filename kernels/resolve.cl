/* resolve.cl — supersample resolve and output encoding, one work-item per output pixel.
 *
 * Kernel resolve(color, gb_obj, background, composited, ss, srgb, width, out_f, out_u8)
 *   color       float4[H*S x W*S]  lit samples, rgb in [0, 1] (shade.cl / gbuffer.cl)
 *   gb_obj      int[H*S x W*S]     NO_OBJECT marks samples with no surface: background
 *   background  float4             rgb of empty samples
 *   composited  int                1: color already holds the background (motion.cl's
 *                                  output), so gb_obj is not read
 *   ss          int                S, samples per pixel along each axis (box filter)
 *   srgb        int                1: encode with the sRGB transfer function (IEC 61966-2-1)
 *   width       int                output width W
 *   out_f       float[H x W x 3]   out: colour after averaging and encoding, in [0, 1], packed
 *                                  rgb (the host reads it as (H, W, 3) with no copy)
 *   out_u8      uchar[H x W x 3]   out: round(255 * out_f), packed rgb
 * Samples are averaged in linear light, after each was clamped (as a UNORM target would).
 * Defines: none.
 */
#include "encode.h"

__kernel void resolve(__global const float4 *color, __global const int *gb_obj,
                      const float4 background, const int composited, const int ss,
                      const int srgb, const int width,
                      __global float *out_f, __global uchar *out_u8)
{
    const int i = get_global_id(0);
    const int x = i % width, y = i / width;
    const int sw = width * ss;
    float3 acc = (float3)(0.0f);
    for (int j = 0; j < ss; ++j)
        for (int k = 0; k < ss; ++k) {
            const int s = (y * ss + j) * sw + x * ss + k;
            acc += (!composited && gb_obj[s] == NO_OBJECT) ? background.xyz
                                                           : f_clamp3(color[s].xyz, 0.0f, 1.0f);
        }
    const float3 c = encode_rgb(acc / (float)(ss * ss), srgb);
    out_f[3 * i] = c.x;  /* vstore3 written out (clshade.h) */
    out_f[3 * i + 1] = c.y;
    out_f[3 * i + 2] = c.z;
    store_rgb8(c, i, out_u8);
}
