/* motion.cl — image-space motion blur: the thesis's camera method and the reconstruction
 * filter of McGuire, Hennessy, Bukowski and Osman (2012) for moving objects.
 *
 * All read the lit samples of a frame rendered at the middle of the exposure and write
 * composited colours (the background filled in where no surface is), on the sample grid.
 * Colours are clamped to [0, 1] first, as a UNORM render target would hold them.
 *
 * Kernel camera_blur — the thesis (its eq. 3.0-3.4; GPU Gems 3, ch. 27), one work-item per
 * sample.  The sample's position H = (x_ndc, y_ndc, z_ndc, 1) comes from the depth buffer;
 * to_start = M_start * M^-1 and to_end = M_end * M^-1 (composed on the host in float64, M the
 * frame's view-projection) reproject it to where it was at the start and will be at the end
 * of the exposure; the colour is the mean of `samples` bilinear fetches spaced evenly along
 * that screen-space segment, centred on the sample.  It sees the camera's motion only.
 *   color       float4[N]   lit samples (shade.cl)
 *   gb_obj      int[N]      NO_OBJECT where no surface (the background colour is used)
 *   gb_depth    float[N]    z_ndc, reversed; 0 where no surface (the far plane)
 *   background  float4      rgb
 *   reproject   Mat4[2]     clip -> clip matrices: [0] to_start, [1] to_end
 *   width, height     int   sample grid
 *   samples     int         taps along the segment (>= 1)
 *   vmax        float       segment lengths are clamped to vmax samples
 *   out         float4[N]   out: blurred colour, w = 1
 *
 * Kernels tile_max, neighbor_max, reconstruct — McGuire et al. 2012, with velocities V as the
 * half-displacement over the exposure (velocity.cl's value / 2), clamped to `tile` samples:
 *   tile_max_rows one work-item per sample row of each tile column: the longest V of the
 *                 row's `tile` samples in that column (rows: float2[height * tiles_x])
 *   tile_max      one work-item per tile x tile block: the longest of its rows' maxima, the
 *                 longest V in it (two passes, so a 4K frame has 10^5 work-items, not 2000)
 *   neighbor_max  one work-item per tile: the longest tile_max of its 3 x 3 neighbourhood,
 *                 the dominant motion that can reach any sample of the tile
 *   reconstruct   one work-item per sample: where the neighbourhood moves less than half a
 *                 sample the colour is kept as is (static regions stay sharp and cost one
 *                 read); elsewhere `samples` taps along the dominant velocity, jittered per
 *                 sample by interleaved gradient noise.  McGuire's cone and cylinder weights
 *                 are replaced by coverage: a tap Y standing for `step` samples of the line,
 *                 whose surface sweeps 2|V_Y| while the shutter is open, covers X for
 *                 step / (2|V_Y|) of the exposure if X lies within |V_Y| of it.  Taps are
 *                 sorted by a soft depth test into three layers, composited front to back:
 *                 surfaces passing in front of X, X's own surface (same depth, X itself
 *                 included with step / (2|V_X|), or 1 when X is still), and what X uncovers
 *                 as it moves (taps behind X within |V_X|).  A static sample next to a moving
 *                 object thus shows the object for exactly the fraction of the exposure it
 *                 is passed over; a moving object's rim becomes see-through where its surface
 *                 covers the rim only part of the time.  Colours are fetched bilinearly.
 *   pack_samples  one work-item per sample, before reconstruct: packed = (colour, linear
 *                 depth), speed = |V|, so that each tap reads five values
 *   gb_vel      float2[N]   velocity.cl
 *   gb_pos      float4[N]   eye-space position (gbuffer.cl); its -z is the linear depth
 *   far         float       the linear depth given to samples with no surface
 *   rows        float2[height * tiles_x]  tile_max_rows output, tile_max input
 *   tmax, nmax  float2[tiles]  tile_max / neighbor_max outputs
 *   packed      float4[N], speed float[N]   pack_samples outputs, reconstruct inputs
 *   out         float4[N]   out: blurred colour, w = 1
 * Signatures
 *   camera_blur(color, gb_obj, gb_depth, background, reproject, width, height, samples, vmax,
 *               out)
 *   tile_max_rows(gb_vel, width, height, tile, tiles_x, rows)
 *   tile_max(rows, height, tile, tiles_x, tmax)
 *   neighbor_max(tmax, tiles_x, tiles_y, nmax)
 *   pack_samples(color, gb_obj, gb_pos, gb_vel, background, far, tile, packed, speed)
 *   reconstruct(packed, speed, nmax, width, height, tile, tiles_x, samples, out)
 * With RESOLVE_U8 defined, camera_blur and reconstruct take resolve.cl's resolve in, for a
 * frame of one sample a pixel whose 8-bit image is all it reads: out is then that image
 * (uchar3 per pixel, packed rgb, though typed float4 *), each blurred colour clamped,
 * encoded (sRGB where RESOLVE_SRGB is 1) and stored as resolve stores it, with no float
 * image between the two: the same bytes as the blur, then resolve.
 * Defines: RESOLVE_U8, RESOLVE_SRGB (above).  The maths is clshade.h's inline functions
 * (f_clamp, f_mix3, length2, ...): PoCL kept OpenCL's clamp, mix, smoothstep and distance as
 * calls in the taps' loop.
 */
#include "clshade.h"
#ifdef RESOLVE_U8
#include "encode.h"
/* resolve's arithmetic at one sample a pixel over a composited colour: clamped, the sum of
 * that one sample (0 + c) over one, encoded */
#ifndef RESOLVE_SRGB
#define RESOLVE_SRGB 0
#endif
#define BLUR_STORE(i, c)                                                                      \
    store_rgb8(encode_rgb(((float3)(0.0f) + f_clamp3((c), 0.0f, 1.0f)) / 1.0f, RESOLVE_SRGB), \
               (i), (__global uchar *)out)
#else
#define BLUR_STORE(i, c) (out[(i)] = (float4)((c), 1.0f))
#endif

inline float3 sample_color(__global const float4 *color, __global const int *gb_obj,
                           const float4 background, const int i)
{
    return gb_obj[i] == NO_OBJECT ? background.xyz : f_clamp3(color[i].xyz, 0.0f, 1.0f);
}

inline float3 bilinear(__global const float4 *color, __global const int *gb_obj,
                       const float4 background, const float2 p, const int width,
                       const int height)
{
    const float fx = f_clamp(p.x - 0.5f, 0.0f, (float)(width - 1));
    const float fy = f_clamp(p.y - 0.5f, 0.0f, (float)(height - 1));
    const int x0 = (int)fx, y0 = (int)fy;
    const int x1 = i_min(x0 + 1, width - 1), y1 = i_min(y0 + 1, height - 1);
    const float ax = fx - (float)x0, ay = fy - (float)y0;
    const float3 a = sample_color(color, gb_obj, background, y0 * width + x0);
    const float3 b = sample_color(color, gb_obj, background, y0 * width + x1);
    const float3 c = sample_color(color, gb_obj, background, y1 * width + x0);
    const float3 d = sample_color(color, gb_obj, background, y1 * width + x1);
    return f_mix3(f_mix3(a, b, ax), f_mix3(c, d, ax), ay);
}

__kernel void camera_blur(__global const float4 *color, __global const int *gb_obj,
                          __global const float *gb_depth, const float4 background,
                          __global const Mat4 *reproject, const int width,
                          const int height, const int samples, const float vmax,
                          __global float4 *out)
{
    const int i = get_global_id(0);
    const int x = i % width, y = i / width;
    const float2 p = (float2)((float)x + 0.5f, (float)y + 0.5f);
    /* excerpt: camera-blur */
    const float4 h = (float4)(p.x / (float)width * 2.0f - 1.0f, 1.0f - p.y / (float)height * 2.0f,
                              gb_depth[i], 1.0f);
    const float2 v = clamp_length(clip_to_samples(mat4_mul(reproject[1], h), width, height)
                                  - clip_to_samples(mat4_mul(reproject[0], h), width, height),
                                  vmax);
    float3 sum = (float3)(0.0f);
    for (int k = 0; k < samples; ++k) {
        const float t = samples > 1 ? (float)k / (float)(samples - 1) - 0.5f : 0.0f;
        sum += bilinear(color, gb_obj, background, p + v * t, width, height);
    }
    /* end excerpt */
    BLUR_STORE(i, sum / (float)samples);  /* out[i] = (sum / samples, 1), or its 8 bits */
}

/* ------------------------------------------------------------------ McGuire et al. 2012 */

inline float2 half_velocity(__global const float2 *gb_vel, const int i, const float tile)
{
    return clamp_length(0.5f * gb_vel[i], tile);
}

__kernel void tile_max_rows(__global const float2 *gb_vel, const int width, const int height,
                            const int tile, const int tiles_x, __global float2 *rows)
{
    const int i = get_global_id(0);
    const int y = i / tiles_x, x0 = (i % tiles_x) * tile;
    if (y >= height)
        return;
    float2 best = (float2)(0.0f);
    float bl = 0.0f;
    for (int x = x0; x < i_min(x0 + tile, width); ++x) {
        const float2 v = half_velocity(gb_vel, y * width + x, (float)tile);
        const float l = dot2(v, v);
        if (l > bl) {  /* the first longest, left to right */
            bl = l;
            best = v;
        }
    }
    rows[i] = best;
}

__kernel void tile_max(__global const float2 *rows, const int height, const int tile,
                       const int tiles_x, __global float2 *tmax)
{
    const int t = get_global_id(0);
    const int tx = t % tiles_x, y0 = (t / tiles_x) * tile;
    float2 best = (float2)(0.0f);
    float bl = 0.0f;
    for (int y = y0; y < i_min(y0 + tile, height); ++y) {
        const float2 v = rows[y * tiles_x + tx];
        const float l = dot2(v, v);
        if (l > bl) {  /* the first longest, top to bottom: row-major first over the tile */
            bl = l;
            best = v;
        }
    }
    tmax[t] = best;
}

__kernel void neighbor_max(__global const float2 *tmax, const int tiles_x, const int tiles_y,
                           __global float2 *nmax)
{
    const int t = get_global_id(0);
    const int tx = t % tiles_x, ty = t / tiles_x;
    float2 best = (float2)(0.0f);
    float bl = 0.0f;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int x = tx + dx, y = ty + dy;
            if (x < 0 || y < 0 || x >= tiles_x || y >= tiles_y)
                continue;
            const float2 v = tmax[y * tiles_x + x];
            const float l = dot2(v, v);
            if (l > bl) {
                bl = l;
                best = v;
            }
        }
    nmax[t] = best;
}

#define SOFT_Z 0.02f /* depth differences below 2% of the nearer depth blend softly */

/* 1 where depth za is in front of zb, fading to 0 over SOFT_Z of relative depth */
inline float in_front(const float za, const float zb)
{
    return f_clamp(1.0f - (za - zb) / (SOFT_Z * f_fmin(za, zb) + 1e-6f), 0.0f, 1.0f);
}

/* 1 while d is within vl, with a soft edge of 5% */
inline float cylinder(const float d, const float vl)
{
    return 1.0f - f_smoothstep(0.95f * vl, 1.05f * vl, d);
}

inline float sample_depth(__global const float4 *gb_pos, __global const int *gb_obj,
                          const float far, const int i)
{
    return gb_obj[i] == NO_OBJECT ? far : -gb_pos[i].z;
}

/* One work-item per sample: what the gather reads of each tap, packed into one float4 and
 * one float so that a tap costs five reads: the colour (clamped, the background where no
 * surface is) with the linear depth in w, and |V| (the half-velocity, clamped to `tile`). */
__kernel void pack_samples(__global const float4 *color, __global const int *gb_obj,
                           __global const float4 *gb_pos, __global const float2 *gb_vel,
                           const float4 background, const float far, const int tile,
                           __global float4 *packed, __global float *speed)
{
    const int i = get_global_id(0);
    packed[i] = (float4)(sample_color(color, gb_obj, background, i),
                         sample_depth(gb_pos, gb_obj, far, i));
    speed[i] = length2(half_velocity(gb_vel, i, (float)tile));
}

__kernel void reconstruct(__global const float4 *packed, __global const float *speed,
                          __global const float2 *nmax, const int width, const int height,
                          const int tile, const int tiles_x, const int samples,
                          __global float4 *out)
{
    const int i = get_global_id(0);
    const int x = i % width, y = i / width;
    const float4 px4 = packed[i];
    const float3 cx = px4.xyz;
    const float2 vn = nmax[(y / tile) * tiles_x + x / tile];
    if (length2(vn) <= 0.5f) {
        BLUR_STORE(i, cx);
        return;
    }
    const float lx = speed[i];
    const float zx = px4.w;
    /* each tap stands for `step` samples of the line; a surface point moving by 2|V| over
     * the exposure covers a sample it passes for step / (2|V|) of the time */
    const float step = 2.0f * length2(vn) / ((float)samples + 1.0f);
    float a_same = f_fmin(1.0f, step / (2.0f * f_fmax(lx, 1e-4f)));
    float3 front = (float3)(0.0f), same = cx * a_same, behind = (float3)(0.0f);
    float a_front = 0.0f, w_behind = 0.0f;
    /* interleaved gradient noise (Jimenez 2014) in [-0.5, 0.5): deterministic per sample */
    const float u = 0.06711056f * (float)x + 0.00583715f * (float)y;
    const float g = 52.9829189f * (u - f_floor(u));
    const float j = (g - f_floor(g)) - 0.5f;
    const float2 px = (float2)((float)x, (float)y);
    /* excerpt: reconstruct-layers */
    for (int k = 0; k < samples; ++k) {
        const float t = -1.0f + 2.0f * ((float)k + j + 1.0f) / ((float)samples + 1.0f);
        /* bilinear colour at q; depth and speed from the nearest of the four samples */
        const float2 q = (float2)(f_clamp(px.x + vn.x * t, 0.0f, (float)(width - 1)),
                                 f_clamp(px.y + vn.y * t, 0.0f, (float)(height - 1)));
        const int x0 = (int)q.x, y0 = (int)q.y;
        const int x1 = i_min(x0 + 1, width - 1), y1 = i_min(y0 + 1, height - 1);
        const float ax = q.x - (float)x0, ay = q.y - (float)y0;
        const float4 p00 = packed[y0 * width + x0], p10 = packed[y0 * width + x1];
        const float4 p01 = packed[y1 * width + x0], p11 = packed[y1 * width + x1];
        const int sx = ax < 0.5f ? x0 : x1, sy = ay < 0.5f ? y0 : y1;
        const int s = sy * width + sx;
        if (s == i)
            continue;
        const float zy = (ay < 0.5f ? (ax < 0.5f ? p00 : p10) : (ax < 0.5f ? p01 : p11)).w;
        const float3 cy = f_mix3(f_mix3(p00.xyz, p10.xyz, ax), f_mix3(p01.xyz, p11.xyz, ax), ay);
        const float ly = speed[s];
        const float d = length2(px - (float2)((float)sx, (float)sy));
        const float f = in_front(zy, zx), b = in_front(zx, zy);
        /* how long Y's surface covers X: Y sweeps X when X is within |V_Y| of it */
        const float cover = cylinder(d, ly) * step / (2.0f * f_fmax(ly, 0.5f * step));
        a_front += f * (1.0f - b) * cover;
        front += f * (1.0f - b) * cover * cy;
        a_same += f * b * cover;
        same += f * b * cover * cy;
        /* what X uncovers as it moves: surfaces behind it, within its own sweep */
        const float wb = b * (1.0f - f) * cylinder(d, lx);
        w_behind += wb;
        behind += wb * cy;
    }
    /* front to back: what passes in front of X, then X's own surface, then what it reveals */
    const float3 cf = a_front > 0.0f ? front / a_front : cx;
    const float3 cs = a_same > 0.0f ? same / a_same : cx;
    const float3 cb = w_behind > 0.0f ? behind / w_behind : cs;
    const float af = f_fmin(a_front, 1.0f), as = f_fmin(a_same, 1.0f);
    const float3 c = af * cf + (1.0f - af) * (as * cs + (1.0f - as) * cb);
        /* end excerpt */
    BLUR_STORE(i, c);  /* out[i] = (c, 1), or its 8 bits */
}
