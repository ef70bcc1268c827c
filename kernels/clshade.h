/* clshade.h — the structs and constants every clshade kernel exchanges.
 *
 * Kernel ABI version 3 (CHANGELOG.md).  Every struct is built from 16-byte vectors only, so
 * its size and member offsets are the same on every OpenCL device and in the numpy
 * structured dtypes that mirror it (clshade/structs.py; tests/test_structs.py checks both
 * against the device).
 *
 * Coordinate conventions
 *   eye space     right-handed, camera at the origin looking down -z, +y up (as OpenGL).
 *   clip space    reversed-Z: z_ndc = z/w is 1 on the near plane and 0 on the far plane
 *                 (perspective and orthographic alike).  Reversed float depth keeps precision
 *                 at far/near ratios of 10^6 (Reed 2015, "Depth Precision Visualized").
 *   screen space  pixel (0,0) is the top-left pixel; y grows downwards; pixel centres are
 *                 at (x + 0.5, y + 0.5).  Vertex positions are snapped to 1/256 pixel
 *                 (SUBPIXEL_BITS) and edge functions are evaluated exactly in 64-bit integers.
 */
#ifndef CLSHADE_H
#define CLSHADE_H

#define CLSHADE_ABI_VERSION 3

#define SUBPIXEL_BITS 8
#define SUBPIXEL_ONE (1 << SUBPIXEL_BITS)
#define SUBPIXEL_HALF (1 << (SUBPIXEL_BITS - 1))

/* The rasteriser's screen tiles are TILE_SIZE x TILE_SIZE pixels, 4, 8 (the default) or 16:
 * one row of a tile is one TILE_SIZE-wide vector in the fine raster (raster.cl). */
#ifndef TILE_SIZE
#define TILE_SIZE 8
#endif
#if TILE_SIZE == 4
#define TILE_SHIFT 2
#elif TILE_SIZE == 8
#define TILE_SHIFT 3
#elif TILE_SIZE == 16
#define TILE_SHIFT 4
#else
#error "TILE_SIZE must be 4, 8 or 16"
#endif

/* No triangle at this pixel (visibility buffer) / no object (G-buffer). */
#define NO_TRIANGLE 0xffffffffu
#define NO_OBJECT (-1)

/* Light kinds (Light.kind.x). */
#define LIGHT_DIRECTIONAL 0
#define LIGHT_POINT 1
#define LIGHT_SPOT 2

/* TriSetup.xy2f.w flag bits. */
#define TRI_BACKFACING 1

/* A light, in eye space.  144 bytes. */
typedef struct {
    float4 position;    /* xyz: eye-space position (point, spot); w = 1 */
    float4 direction;   /* xyz: unit vector, the way the light travels (directional) or the
                           spot axis (spot), eye space; w = 0 */
    float4 ambient;     /* rgb; a unused */
    float4 diffuse;     /* rgb */
    float4 specular;    /* rgb */
    float4 attenuation; /* x, y, z: constant, linear, quadratic coefficients; w unused */
    float4 spot;        /* x: cos(inner cone), y: cos(outer cone); zw unused */
    float4 shadow;      /* x: constant depth bias, y: slope-scaled bias, z: normal offset (all in
                           shadow-map texels); w: light size for PCSS (world units for perspective
                           maps, tan of the angular diameter for orthographic ones) */
    int4 kind;          /* x: LIGHT_*; y: index of its first ShadowFace; z: number of faces
                           (0: casts no shadow, 1, or 6 for a cube); w reserved (0) */
} Light;

/* A material (per object).  80 bytes. */
typedef struct {
    float4 ambient;   /* rgb */
    float4 diffuse;   /* rgb */
    float4 specular;  /* rgb */
    float4 emission;  /* rgb */
    float4 params;    /* x: shininess (Phong exponent, >= 0); y: 1 if the object receives shadows,
                         0 if not; zw reserved */
} Material;

/* A row-major 4x4 matrix as four float4 rows.  64 bytes, the layout of a float16, but
 * 16-byte aligned and never a 16-wide vector (Oclgrind's uninitialised-value check
 * misreads float16 lanes; float4 rows cost nothing on any device). */
typedef struct {
    float4 r[4];
} Mat4;

/* Per-object transforms for the vertex stage.  128 bytes. */
typedef struct {
    Mat4 modelview;     /* model -> eye */
    Mat4 normal;        /* upper 3x3 is the inverse-transpose of modelview's */
} ObjectXform;

/* Per-object motion over a frame's exposure, for velocity.cl.  128 bytes. */
typedef struct {
    Mat4 clip_start;     /* model -> clip at the start of the exposure */
    Mat4 clip_end;       /* ... at its end (the camera's projection x view x model then) */
} ObjectMotion;

/* One face of a light's shadow map.  160 bytes.  Maps are float z_ndc (reversed: 1 near,
 * 0 far; -1 where nothing was drawn) stored row-major, one after another, in one atlas. */
typedef struct {
    Mat4 eye_to_clip;     /* camera eye space -> this face's clip space */
    int4 map;             /* x: index of its first texel in the atlas, y: width, z: height,
                             w: 1 if orthographic, 0 if perspective */
    float4 range;         /* x: near, y: far (the face's linear depth range); z: world size of a
                             texel, per unit of depth (perspective) or absolute (orthographic) */
    Mat4 plane_to_clip;   /* the inverse transpose of eye_to_clip: takes an eye-space plane
                             (a, b, c, d), a x + b y + c z + d = 0, to the face's clip space */
} ShadowFace;

/* One rasterisable triangle after clipping and setup.  128 bytes.
 * Vertices are ordered so that the signed area in screen space is positive. */
typedef struct {
    int4 xy01;     /* x0, y0, x1, y1: snapped screen positions, 1/256 pixel units */
    int4 xy2f;     /* x2, y2, index of the source triangle, flags (TRI_*) */
    int4 bbox;     /* covered pixel range: xmin, ymin, xmax, ymax (inclusive, on screen) */
    float4 depth;  /* x, y, z: z_ndc of the three vertices (reversed, 1 = near); w: 1/area */
    float4 invw;   /* x, y, z: 1/w_clip of the three vertices; w unused */
    float4 bary0;  /* xyz: barycentric coordinates of vertex 0 in the source triangle */
    float4 bary1;  /* ... of vertex 1 */
    float4 bary2;  /* ... of vertex 2 */
} TriSetup;

/* Sample coordinates (x right, y down) of clip-space point c on a width x height grid; w is
 * clamped to a small positive value, so a point behind the eye still gives finite numbers. */
inline float2 clip_to_samples(const float4 c, const int width, const int height)
{
    const float w = fmax(c.w, 1e-6f);
    return (float2)((c.x / w * 0.5f + 0.5f) * (float)width,
                    (0.5f - c.y / w * 0.5f) * (float)height);
}

/* v shortened to at most vmax; a non-finite length gives 0. */
inline float2 clamp_length(const float2 v, const float vmax)
{
    const float l = length(v);
    if (!isfinite(l))
        return (float2)(0.0f);
    return l > vmax ? v * (vmax / l) : v;
}

/* Row-major 4x4 matrix times column vector. */
inline float4 mat4_mul(const Mat4 m, const float4 v)
{
    return (float4)(dot(m.r[0], v), dot(m.r[1], v), dot(m.r[2], v), dot(m.r[3], v));
}

#endif
