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
                  size_t stride, const char *comment, png_failure *failure) {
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
  if (comment) {
    png_text text;
    memset(&text, 0, sizeof text);
    text.compression = PNG_TEXT_COMPRESSION_NONE;
    text.key = (png_charp) "Comment";
    text.text = (png_charp)comment;
    png_set_text(png, info, &text, 1);
  }
  png_write_info(png, info);
  for (uint32_t y = 0; y < height; y++)
    png_write_row(png, (png_const_bytep)(pixels + (size_t)y * stride));
  png_write_end(png, NULL);
  png_destroy_write_struct(&png, &info);
  return 0;
}

gf_status tool_png_write(const char *path, uint32_t width, uint32_t height, int channels,
                         const uint8_t *pixels, size_t stride, gf_error *err) {
  return tool_png_write_comment(path, width, height, channels, pixels, stride, NULL, err);
}

gf_status tool_png_write_comment(const char *path, uint32_t width, uint32_t height, int channels,
                                 const uint8_t *pixels, size_t stride, const char *comment,
                                 gf_error *err) {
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
  if (encode(fp, width, height, channels, pixels, stride, comment, &failure)) {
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

/* A 3 x 5 font for the legend's numbers: each glyph five rows of 3 bits. */
static const struct {
  char c;
  uint8_t rows[5];
} glyphs[] = {{'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}},
              {'3', {7, 1, 7, 1, 7}}, {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}},
              {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}}, {'8', {7, 5, 7, 5, 7}},
              {'9', {7, 5, 7, 1, 7}}, {'.', {0, 0, 0, 0, 2}}, {'-', {0, 0, 7, 0, 0}},
              {'+', {0, 2, 7, 2, 0}}, {'e', {0, 3, 7, 4, 3}}, {'n', {0, 6, 5, 5, 5}},
              {'a', {0, 3, 5, 5, 3}}, {'i', {2, 0, 2, 2, 2}}, {'f', {3, 4, 6, 4, 4}},
              {'X', {5, 5, 2, 5, 5}}, {'Y', {5, 5, 2, 2, 2}}, {'Z', {7, 1, 2, 4, 7}},
              {'R', {6, 5, 6, 5, 5}}, {'G', {7, 4, 5, 5, 7}}, {'B', {6, 5, 6, 5, 6}},
              {'u', {0, 5, 5, 5, 7}}, {'v', {0, 5, 5, 5, 2}}};

/* Draws s at (x, y), 2 pixels per font pixel, white; returns the width. */
static uint32_t draw_text(uint8_t *rgb, uint32_t w, uint32_t h, uint32_t x, uint32_t y,
                          const char *s) {
  uint32_t x0 = x;
  for (; *s; s++, x += 8) {
    const uint8_t *rows = NULL;
    for (size_t g = 0; g < sizeof glyphs / sizeof *glyphs; g++)
      if (glyphs[g].c == *s)
        rows = glyphs[g].rows;
    for (int r = 0; rows && r < 10; r++)
      for (int c = 0; c < 6; c++)
        if ((rows[r / 2] >> (2 - c / 2)) & 1) {
          uint32_t px = x + (uint32_t)c, py = y + (uint32_t)r;
          if (px < w && py < h)
            memset(rgb + 3 * ((size_t)py * w + px), 255, 3);
        }
  }
  return x - x0;
}

static uint32_t text_width(const char *s) {
  return (uint32_t)strlen(s) * 8;
}

/* One legend row at y0 (TOOL_PNG_LEGEND_HEIGHT rows): a bar over the width,
 * coloured by t in [0,1] through tool_colormap (channel < 0) or as that one
 * channel's ramp (linear bytes, or sRGB-encoded when srgb), lo under its
 * left end, hi under its right end, the name (if any) between them. */
static void draw_legend_row(uint8_t *rgb, uint32_t W, uint32_t H, uint32_t y0, int channel,
                            int srgb, const char *name, double lo, double hi) {
  for (uint32_t x = 2; x + 2 < W; x++) {
    double t = (double)(x - 2) / (double)(W - 5);
    uint8_t c[3] = {0, 0, 0};
    if (channel < 0)
      tool_colormap(t, c);
    else
      c[channel] = srgb ? tool_srgb8(t) : (uint8_t)(t * 255 + 0.5);
    for (uint32_t y = y0 + 3; y < y0 + 11; y++)
      memcpy(rgb + 3 * ((size_t)y * W + x), c, 3);
  }
  char a[32], b[32];
  snprintf(a, sizeof a, "%.4g", lo);
  snprintf(b, sizeof b, "%.4g", hi);
  uint32_t aw = draw_text(rgb, W, H, 2, y0 + 15, a);
  uint32_t bx = text_width(b) + 2 < W ? W - 2 - text_width(b) : W;
  if (bx > aw + 2)
    draw_text(rgb, W, H, bx, y0 + 15, b);
  if (name && (W - text_width(name)) / 2 > aw + 8 &&
      (W + text_width(name)) / 2 + 8 < bx)
    draw_text(rgb, W, H, (W - text_width(name)) / 2, y0 + 15, name);
}

gf_status tool_png_write_scalar(const char *path, uint32_t width, uint32_t height,
                                const float *values, size_t stride, size_t row_stride, double lo,
                                double hi, const char *label, gf_error *err) {
  if (width == 0 || height == 0 || width > 65535 || height > 65535)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: cannot write a %u x %u picture", path, width,
                        height);
  const uint32_t W = width < TOOL_PNG_LEGEND_MIN_WIDTH ? TOOL_PNG_LEGEND_MIN_WIDTH : width;
  const uint32_t H = height + TOOL_PNG_LEGEND_HEIGHT;
  if (H > 65535)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: cannot write a %u x %u picture", path, W, H);
  uint8_t *rgb = calloc((size_t)W * H, 3);
  if (!rgb)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %u x %u picture", W, H);
  double range = hi - lo;
  /* The legend: a bar from lo to hi over the width, the numbers under it. */
  draw_legend_row(rgb, W, H, height, -1, 0, NULL, lo, hi);
  char comment[256];
  snprintf(comment, sizeof comment, "%s: %.9g .. %.9g", label ? label : "value", lo, hi);
  for (uint32_t y = 0; y < height; y++)
    for (uint32_t x = 0; x < width; x++) {
      double v = values[(size_t)y * row_stride + (size_t)x * stride];
      uint8_t *p = rgb + 3 * ((size_t)y * W + x);
      if (!isfinite(v)) {
        p[0] = TOOL_PNG_MISS_R, p[1] = TOOL_PNG_MISS_G, p[2] = TOOL_PNG_MISS_B;
        continue;
      }
      tool_colormap(range > 0 ? (v - lo) / range : 0.5, p);
    }
  gf_status s = tool_png_write_comment(path, W, H, 3, rgb, (size_t)W * 3, comment, err);
  free(rgb);
  return s;
}

gf_status tool_png_write_channels(const char *path, uint32_t width, uint32_t height,
                                  const uint8_t *pixels, size_t stride, const char *label,
                                  int count, const tool_png_channel *channels, const char *note,
                                  gf_error *err) {
  if (width == 0 || height == 0 || width > 65535 || height > 65535)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: cannot write a %u x %u picture", path, width,
                        height);
  if (count < 1 || count > 3 || !pixels || stride < (size_t)width * 3)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: bad pixel layout", path);
  const uint32_t W = width < TOOL_PNG_LEGEND_MIN_WIDTH ? TOOL_PNG_LEGEND_MIN_WIDTH : width;
  const uint32_t H = height + (uint32_t)count * TOOL_PNG_LEGEND_HEIGHT;
  if (H > 65535)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: cannot write a %u x %u picture", path, W, H);
  uint8_t *rgb = calloc((size_t)W * H, 3);
  if (!rgb)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %u x %u picture", W, H);
  for (uint32_t y = 0; y < height; y++)
    memcpy(rgb + 3 * (size_t)y * W, pixels + (size_t)y * stride, 3 * (size_t)width);
  char comment[512];
  int len = snprintf(comment, sizeof comment, "%s:", label ? label : "value");
  for (int k = 0; k < count; k++) {
    const tool_png_channel *c = &channels[k];
    draw_legend_row(rgb, W, H, height + (uint32_t)k * TOOL_PNG_LEGEND_HEIGHT, c->channel, c->srgb,
                    c->name, c->lo, c->hi);
    if (len > 0 && (size_t)len < sizeof comment)
      len += snprintf(comment + len, sizeof comment - (size_t)len, "%s %s %.9g .. %.9g",
                      k ? "," : "", c->name, c->lo, c->hi);
  }
  if (note && len > 0 && (size_t)len < sizeof comment)
    snprintf(comment + len, sizeof comment - (size_t)len, "; %s", note);
  gf_status s = tool_png_write_comment(path, W, H, 3, rgb, (size_t)W * 3, comment, err);
  free(rgb);
  return s;
}
