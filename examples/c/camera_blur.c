/* camera_blur.c — clshade's motion-blur kernel from C, with nothing of clshade's Python.
 *
 *   cc -O2 -o camera_blur camera_blur.c -lOpenCL        (Debian: ocl-icd-opencl-dev)
 *   ./camera_blur INPUT_DIR OUTPUT_PREFIX
 *
 * INPUT_DIR holds a frame's buffers in the layouts of kernels/motion.cl (docs/kernels.md):
 *   params.txt    "W H SAMPLES VMAX BG_R BG_G BG_B KERNEL_DIR"
 *   color.f32     float4[W*H]  lit colours          obj.i32     int[W*H]  object, -1: none
 *   depth.f32     float[W*H]   z_ndc, reversed      reproject.f32  Mat4[2] (32 floats)
 * It builds KERNEL_DIR/motion.cl (with -I KERNEL_DIR for clshade.h) on the first OpenCL
 * device (or platform $CLSHADE_C_PLATFORM's), runs camera_blur once, and writes
 * OUTPUT_PREFIX.f32 (float rgb[W*H], clamped to [0, 1] as clshade's resolve does) and
 * OUTPUT_PREFIX.ppm.  Exit status 1 with a message on any failure.
 */
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void die(const char *what, cl_int err)
{
    fprintf(stderr, "camera_blur: %s (OpenCL error %d)\n", what, (int)err);
    exit(1);
}

static void *slurp(const char *dir, const char *name, size_t want)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "camera_blur: cannot open %s\n", path);
        exit(1);
    }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    if (want && (size_t)n != want) {
        fprintf(stderr, "camera_blur: %s has %ld bytes, expected %zu\n", path, n, want);
        exit(1);
    }
    char *buf = malloc((size_t)n + 1);
    if (fread(buf, 1, (size_t)n, f) != (size_t)n) {
        fprintf(stderr, "camera_blur: cannot read %s\n", path);
        exit(1);
    }
    buf[n] = 0;
    fclose(f);
    return buf;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: camera_blur INPUT_DIR OUTPUT_PREFIX\n");
        return 2;
    }
    const char *dir = argv[1], *prefix = argv[2];
    int w, h, samples;
    float vmax, bg[4] = {0, 0, 0, 0};
    char kdir[2048];
    char *params = slurp(dir, "params.txt", 0);
    if (sscanf(params, "%d %d %d %f %f %f %f %2047s", &w, &h, &samples, &vmax, &bg[0], &bg[1],
               &bg[2], kdir) != 8 || w <= 0 || h <= 0 || samples <= 0) {
        fprintf(stderr, "camera_blur: %s/params.txt: expected W H SAMPLES VMAX R G B DIR\n", dir);
        return 1;
    }
    const size_t n = (size_t)w * h;
    float *color = slurp(dir, "color.f32", 16 * n);
    int *obj = slurp(dir, "obj.i32", 4 * n);
    float *depth = slurp(dir, "depth.f32", 4 * n);
    float *reproject = slurp(dir, "reproject.f32", 32 * 4);

    cl_uint np = 0;
    cl_platform_id plats[16];
    cl_int err = clGetPlatformIDs(16, plats, &np);
    if (err != CL_SUCCESS || np == 0)
        die("no OpenCL platform (install an ICD, e.g. Debian's pocl-opencl-icd)", err);
    const char *pick = getenv("CLSHADE_C_PLATFORM");
    cl_uint pi = pick ? (cl_uint)atoi(pick) : 0;
    if (pi >= np)
        die("CLSHADE_C_PLATFORM is out of range", CL_INVALID_PLATFORM);
    cl_device_id dev;
    if ((err = clGetDeviceIDs(plats[pi], CL_DEVICE_TYPE_ALL, 1, &dev, NULL)) != CL_SUCCESS)
        die("no device on the platform", err);
    char name[256];
    clGetDeviceInfo(dev, CL_DEVICE_NAME, sizeof name, name, NULL);
    cl_context ctx = clCreateContext(NULL, 1, &dev, NULL, NULL, &err);
    if (err != CL_SUCCESS)
        die("clCreateContext", err);
    cl_command_queue q = clCreateCommandQueue(ctx, dev, 0, &err);
    if (err != CL_SUCCESS)
        die("clCreateCommandQueue", err);

    char path[4096], opts[4200];
    snprintf(path, sizeof path, "%s/motion.cl", kdir);
    const char *src = slurp(kdir, "motion.cl", 0);
    cl_program prg = clCreateProgramWithSource(ctx, 1, &src, NULL, &err);
    snprintf(opts, sizeof opts, "-I %s", kdir);
    if (clBuildProgram(prg, 1, &dev, opts, NULL, NULL) != CL_SUCCESS) {
        size_t len = 0;
        clGetProgramBuildInfo(prg, dev, CL_PROGRAM_BUILD_LOG, 0, NULL, &len);
        char *log = malloc(len + 1);
        clGetProgramBuildInfo(prg, dev, CL_PROGRAM_BUILD_LOG, len, log, NULL);
        log[len] = 0;
        fprintf(stderr, "camera_blur: building %s failed:\n%s\n", path, log);
        return 1;
    }
    cl_kernel k = clCreateKernel(prg, "camera_blur", &err);
    if (err != CL_SUCCESS)
        die("clCreateKernel camera_blur", err);

    const cl_mem_flags in = CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR;
    cl_mem b_color = clCreateBuffer(ctx, in, 16 * n, color, &err);
    cl_mem b_obj = clCreateBuffer(ctx, in, 4 * n, obj, &err);
    cl_mem b_depth = clCreateBuffer(ctx, in, 4 * n, depth, &err);
    cl_mem b_rep = clCreateBuffer(ctx, in, 32 * 4, reproject, &err);
    cl_mem b_out = clCreateBuffer(ctx, CL_MEM_WRITE_ONLY, 16 * n, NULL, &err);
    if (err != CL_SUCCESS)
        die("clCreateBuffer", err);
    /* camera_blur(color, gb_obj, gb_depth, background, reproject, width, height, samples,
     *             vmax, out): docs/kernels.md */
    int a = 0;
    err = clSetKernelArg(k, a++, sizeof(cl_mem), &b_color);
    err |= clSetKernelArg(k, a++, sizeof(cl_mem), &b_obj);
    err |= clSetKernelArg(k, a++, sizeof(cl_mem), &b_depth);
    err |= clSetKernelArg(k, a++, sizeof(cl_float4), bg);
    err |= clSetKernelArg(k, a++, sizeof(cl_mem), &b_rep);
    err |= clSetKernelArg(k, a++, sizeof(int), &w);
    err |= clSetKernelArg(k, a++, sizeof(int), &h);
    err |= clSetKernelArg(k, a++, sizeof(int), &samples);
    err |= clSetKernelArg(k, a++, sizeof(float), &vmax);
    err |= clSetKernelArg(k, a++, sizeof(cl_mem), &b_out);
    if (err != CL_SUCCESS)
        die("clSetKernelArg", err);
    if ((err = clEnqueueNDRangeKernel(q, k, 1, NULL, &n, NULL, 0, NULL, NULL)) != CL_SUCCESS)
        die("clEnqueueNDRangeKernel", err);
    float *out = malloc(16 * n);
    if ((err = clEnqueueReadBuffer(q, b_out, CL_TRUE, 0, 16 * n, out, 0, NULL, NULL)))
        die("clEnqueueReadBuffer", err);

    float *rgb = malloc(12 * n);
    unsigned char *px = malloc(3 * n);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            float v = out[4 * i + c];
            v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
            rgb[3 * i + c] = v;
            px[3 * i + c] = (unsigned char)(v * 255.0f + 0.5f);
        }
    snprintf(path, sizeof path, "%s.f32", prefix);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(rgb, 12, n, f) != n)
        die("cannot write the .f32 output", 0);
    fclose(f);
    snprintf(path, sizeof path, "%s.ppm", prefix);
    f = fopen(path, "wb");
    if (!f)
        die("cannot write the .ppm output", 0);
    fprintf(f, "P6\n%d %d\n255\n", w, h);
    fwrite(px, 3, n, f);
    fclose(f);
    printf("camera_blur: %dx%d, %d samples on %s\n", w, h, samples, name);
    return 0;
}
