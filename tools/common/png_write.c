/* PNG pictures for the commands (png_write.h), through libpng. */
#include "png_write.h"

#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"

typedef struct png_failure {
  char message[256];
} png_failure;

static void on_png_error(png_structp png, png_const_charp msg) {
  png_failure *f = png_get_error_ptr(png);
  if (f)
    snprintf(f->message, sizeof f->message, "%s", msg);
  png_longjmp(png, 1);
}

static void on_png_warning(png_structp png, png_const_charp msg) {
  (void)png, (void)msg;
}

/* Separate from tool_png_write so that nothing the setjmp may return to
 * lives in a register that longjmp clobbers. */
static int encode(FILE *fp, uint32_t width, uint32_t height, int channels, const uint8_t *pixels,
                  size_t stride, png_failure *failure) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, failure, on_png_error, on_png_warning);
  if (!png)
    return -1;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, NULL);
    return -1;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return -1;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, width, height, 8,
               channels == 4 ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (uint32_t y = 0; y < height; y++)
    png_write_row(png, (png_const_bytep)(pixels + (size_t)y * stride));
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  return 0;
}

gf_status tool_png_write(const char *path, uint32_t width, uint32_t height, int channels,
                         const uint8_t *pixels, size_t stride, gf_error *err) {
  if (width == 0 || height == 0 || width > 65535 || height > 65535)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: cannot write a %u x %u picture", path, width,
                        height);
  if ((channels != 3 && channels != 4) || stride < (size_t)width * channels || !pixels)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: bad pixel layout", path);
  gf_atomic_file *f = NULL;
  FILE *fp = NULL;
  gf_status s = gf_atomic_open(path, &f, &fp, err);
  if (s)
    return s;
  png_failure failure = {{0}};
  if (encode(fp, width, height, channels, pixels, stride, &failure)) {
    gf_atomic_abort(f);
    return gf_error_set(err, GF_ERR_IO, "%s: cannot write PNG: %s", path,
                        failure.message[0] ? failure.message : "out of memory");
  }
  return gf_atomic_commit(f, err);
}

void tool_colormap(double t, uint8_t rgb[3]) {
  static const double anchor[5][3] = {
      {13, 8, 135}, {126, 3, 168}, {204, 71, 120}, {248, 149, 64}, {240, 249, 33}};
  if (!(t > 0))
    t = 0;
  if (t > 1)
    t = 1;
  double x = t * 4;
  int i = (int)x;
  if (i > 3)
    i = 3;
  double a = x - i;
  for (int k = 0; k < 3; k++) {
    double v = anchor[i][k] * (1 - a) + anchor[i + 1][k] * a;
    rgb[k] = (uint8_t)(v + 0.5);
  }
}

uint8_t tool_srgb8(double v) {
  if (!(v > 0))
    return 0;
  if (v >= 1)
    return 255;
  double s = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055;
  return (uint8_t)(s * 255 + 0.5);
}

gf_status tool_png_write_scalar(const char *path, uint32_t width, uint32_t height,
                                const float *values, size_t stride, size_t row_stride, double lo,
                                double hi, gf_error *err) {
  if (width == 0 || height == 0 || width > 65535 || height > 65535)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: cannot write a %u x %u picture", path, width,
                        height);
  uint8_t *rgb = malloc((size_t)width * height * 3);
  if (!rgb)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %u x %u picture", width, height);
  double range = hi - lo;
  for (uint32_t y = 0; y < height; y++)
    for (uint32_t x = 0; x < width; x++) {
      double v = values[(size_t)y * row_stride + (size_t)x * stride];
      uint8_t *p = rgb + 3 * ((size_t)y * width + x);
      if (!isfinite(v)) {
        p[0] = TOOL_PNG_MISS_R, p[1] = TOOL_PNG_MISS_G, p[2] = TOOL_PNG_MISS_B;
        continue;
      }
      tool_colormap(range > 0 ? (v - lo) / range : 0.5, p);
    }
  gf_status s = tool_png_write(path, width, height, 3, rgb, (size_t)width * 3, err);
  free(rgb);
  return s;
}
