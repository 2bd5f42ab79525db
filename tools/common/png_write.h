/* tools/common/png_write.h - a small PNG writer for the commands' pictures
 * (gf-inspect --png, gf-view): 8-bit RGB or RGBA, written atomically through
 * gf/io.h, deterministic (no time chunk), and helpers that turn float data
 * into colors. Not part of libgf. */
#ifndef GF_PNG_WRITE_H
#define GF_PNG_WRITE_H

#include <stddef.h>
#include <stdint.h>

#include "gf/status.h"

/* The color tool_png_write_scalar() gives non-finite values (misses). */
#define TOOL_PNG_MISS_R 255
#define TOOL_PNG_MISS_G 0
#define TOOL_PNG_MISS_B 255

/* Writes width x height pixels of `channels` (3: RGB, 4: RGBA) bytes each;
 * row y starts at pixels + y * stride (stride in bytes, >= width * channels).
 * Row 0 is the top of the picture. "-" writes to standard output. Fails with
 * GF_ERR_ARGUMENT on a bad size (0, or more than 65535 either way), GF_ERR_IO
 * when the file cannot be written. */
gf_status tool_png_write(const char *path, uint32_t width, uint32_t height, int channels,
                         const uint8_t *pixels, size_t stride, gf_error *err);

/* A perceptually ordered colormap, dark blue (t = 0) through magenta and
 * orange to yellow (t = 1); t is clamped to [0,1]. */
void tool_colormap(double t, uint8_t rgb[3]);

/* Linear [0,1] to an sRGB-encoded byte (clamped). */
uint8_t tool_srgb8(double linear);

/* As tool_png_write, with a text chunk "Comment" holding `comment` (NULL:
 * none). */
gf_status tool_png_write_comment(const char *path, uint32_t width, uint32_t height, int channels,
                                 const uint8_t *pixels, size_t stride, const char *comment,
                                 gf_error *err);

/* Writes one float per pixel through tool_colormap, mapping [lo, hi] onto
 * [0, 1] (lo == hi: everything 0.5). Value (x, y) is
 * values[y * row_stride + x * stride] (strides in floats). Non-finite values
 * get the TOOL_PNG_MISS color. Below the picture, a legend: the colour bar
 * from lo (left) to hi (right) with both numbers drawn under its ends (the
 * picture is widened to TOOL_PNG_LEGEND_MIN_WIDTH if narrower, on black);
 * the PNG's Comment chunk says "LABEL: LO .. HI". */
gf_status tool_png_write_scalar(const char *path, uint32_t width, uint32_t height,
                                const float *values, size_t stride, size_t row_stride, double lo,
                                double hi, const char *label, gf_error *err);

/* One colour channel of an RGB picture, for its legend: the channel's name
 * (drawn with digits and the letters X Y Z R G B u v only), which byte
 * (0 red, 1 green, 2 blue) it drives, the values lo and hi that byte 0 and
 * 255 stand for, and whether the byte is sRGB-encoded (else linear). */
typedef struct tool_png_channel {
  const char *name;
  int channel;
  int srgb;
  double lo, hi;
} tool_png_channel;

/* Writes an RGB picture (as tool_png_write, 3 channels) whose colours encode
 * `count` (1..3) values: under it, one legend row per channel, the bar that
 * channel's ramp from black, lo and hi under its ends, the name between
 * them (TOOL_PNG_LEGEND_HEIGHT rows each; widened to
 * TOOL_PNG_LEGEND_MIN_WIDTH if narrower, on black). The Comment chunk says
 * "LABEL: NAME LO .. HI, NAME LO .. HI[; NOTE]". */
gf_status tool_png_write_channels(const char *path, uint32_t width, uint32_t height,
                                  const uint8_t *pixels, size_t stride, const char *label,
                                  int count, const tool_png_channel *channels, const char *note,
                                  gf_error *err);

/* The legend's size: TOOL_PNG_LEGEND_HEIGHT rows under the picture. */
#define TOOL_PNG_LEGEND_HEIGHT 28
#define TOOL_PNG_LEGEND_MIN_WIDTH 200

#endif
