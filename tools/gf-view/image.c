/* The images a scene names (scene.h): OpenEXR files read with OpenEXR's C
 * API, safe on untrusted input, and what both renderers compute from them
 * and from the procedural sky: the environment's light in a direction and a
 * material's textured albedo (formats/scene.md, "Environment" and
 * "Materials"). trace.glsl's envColor and materialAlbedo compute the same in
 * single precision; keep them in step. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

#include "gf/io.h"
#include "scene.h"

#define PI 3.14159265358979323846
/* An image file is read whole first: at most this many bytes. */
#define MAX_IMAGE_BYTES ((size_t)1 << 30)

typedef struct mem_stream {
  const unsigned char *data;
  uint64_t size;
  char msg[256];
} mem_stream;

static int64_t mem_read(exr_const_context_t ctx, void *ud, void *buffer, uint64_t sz,
                        uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
  (void)ctx, (void)error_cb;
  mem_stream *m = ud;
  if (offset > m->size)
    return -1;
  uint64_t n = m->size - offset < sz ? m->size - offset : sz;
  memcpy(buffer, m->data + offset, (size_t)n);
  return (int64_t)n;
}

static int64_t mem_size(exr_const_context_t ctx, void *ud) {
  (void)ctx;
  return (int64_t)((const mem_stream *)ud)->size;
}

static void on_error(exr_const_context_t ctx, exr_result_t code, const char *msg) {
  void *ud = NULL;
  if (exr_get_user_data(ctx, &ud) == EXR_ERR_SUCCESS && ud)
    snprintf(((mem_stream *)ud)->msg, sizeof((mem_stream *)ud)->msg, "%s",
             msg ? msg : exr_get_default_error_message(code));
}

/* "SCENE:LINE: FILE: what" for image k. */
static gf_status image_fail(const scene *s, const scene_image *im, gf_error *err, gf_status code,
                            const char *what) {
  return gf_error_set(err, code, "%s:%d: %s: %s", s->path, im->line, im->path, what);
}

static gf_status decode(const scene *s, scene_image *im, exr_context_t ctx, mem_stream *m,
                        gf_error *err) {
  char what[512];
  int parts = 0;
  exr_get_count(ctx, &parts);
  if (parts != 1)
    return image_fail(s, im, err, GF_ERR_UNSUPPORTED, "a multi-part EXR; give a one-part RGB image");
  exr_storage_t storage;
  if (exr_get_storage(ctx, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE)
    return image_fail(s, im, err, GF_ERR_UNSUPPORTED,
                      "not a scanline EXR (tiled or deep); give a scanline RGB image");
  exr_attr_box2i_t dw;
  if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS)
    return image_fail(s, im, err, GF_ERR_FORMAT, "no data window");
  int64_t w = (int64_t)dw.max.x - dw.min.x + 1, h = (int64_t)dw.max.y - dw.min.y + 1;
  if (w < 1 || h < 1 || w > SCENE_MAX_IMAGE_SIDE || h > SCENE_MAX_IMAGE_SIDE) {
    snprintf(what, sizeof what, "%lld x %lld pixels: an image may have 1 to %d a side",
             (long long)w, (long long)h, SCENE_MAX_IMAGE_SIDE);
    return image_fail(s, im, err, GF_ERR_LIMIT, what);
  }
  const exr_attr_chlist_t *ch = NULL;
  if (exr_get_channels(ctx, 0, &ch) != EXR_ERR_SUCCESS || !ch)
    return image_fail(s, im, err, GF_ERR_FORMAT, "no channel list");
  static const char *const rgb[3] = {"R", "G", "B"};
  int found[3] = {0, 0, 0};
  double raw = 0;
  for (int i = 0; i < ch->num_channels; i++) {
    const exr_attr_chlist_entry_t *e = &ch->entries[i];
    if (e->x_sampling != 1 || e->y_sampling != 1)
      continue;
    raw += (double)w * h * (e->pixel_type == EXR_PIXEL_HALF ? 2 : 4);
    for (int k = 0; k < 3; k++)
      if (e->name.str && strcmp(e->name.str, rgb[k]) == 0) {
        if (e->pixel_type != EXR_PIXEL_HALF && e->pixel_type != EXR_PIXEL_FLOAT) {
          snprintf(what, sizeof what, "channel %s is not HALF or FLOAT", rgb[k]);
          return image_fail(s, im, err, GF_ERR_FORMAT, what);
        }
        found[k] = 1;
      }
  }
  if (!found[0] || !found[1] || !found[2]) {
    int gimage = 0;
    for (int i = 0; i < ch->num_channels; i++)
      gimage |= ch->entries[i].name.str && strcmp(ch->entries[i].name.str, "P.X") == 0;
    snprintf(what, sizeof what, "not an RGB image: no R, G and B channels%s",
             gimage ? " (it is a geometry image)" : "");
    return image_fail(s, im, err, GF_ERR_FORMAT, what);
  }
  /* No lossless or lossy EXR compression packs more than ~1000:1 (RLE of a
   * constant image is the best case): a header that claims more pixels
   * than that is truncated or corrupt, caught before allocating. */
  if (raw > (double)m->size * 1024 + 65536)
    return image_fail(s, im, err, GF_ERR_FORMAT,
                      "the header's pixels cannot fit in the file (truncated or corrupt)");
  float *px = malloc((size_t)w * h * 3 * sizeof *px);
  if (!px)
    return image_fail(s, im, err, GF_ERR_NOMEM, "out of memory");
  for (size_t i = 0; i < (size_t)w * h * 3; i++)
    px[i] = 0;
  int32_t lines = 0;
  gf_status st = GF_OK;
  exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
  int inited = 0;
  if (exr_get_scanlines_per_chunk(ctx, 0, &lines) != EXR_ERR_SUCCESS || lines < 1)
    st = image_fail(s, im, err, GF_ERR_FORMAT, "bad scanlines per chunk");
  for (int64_t y = dw.min.y; !st && y <= dw.max.y; y += lines) {
    exr_chunk_info_t ci;
    exr_result_t rv = exr_read_scanline_chunk_info(ctx, 0, (int)y, &ci);
    if (rv == EXR_ERR_SUCCESS)
      rv = inited ? exr_decoding_update(ctx, 0, &ci, &dec)
                  : exr_decoding_initialize(ctx, 0, &ci, &dec);
    int first = !inited;
    if (rv == EXR_ERR_SUCCESS) {
      inited = 1;
      size_t row0 = (size_t)(ci.start_y - dw.min.y);
      for (int c = 0; c < dec.channel_count; c++) {
        exr_coding_channel_info_t *cc = &dec.channels[c];
        cc->decode_to_ptr = NULL;
        for (int k = 0; k < 3; k++)
          if (strcmp(cc->channel_name, rgb[k]) == 0 && cc->x_samples == 1 && cc->y_samples == 1)
            cc->decode_to_ptr = (uint8_t *)(px + 3 * row0 * (size_t)w + k);
        cc->user_pixel_stride = 3 * sizeof(float);
        cc->user_line_stride = (int32_t)(3 * sizeof(float) * w);
        cc->user_bytes_per_element = 4;
        cc->user_data_type = EXR_PIXEL_FLOAT;
      }
      if (first)
        rv = exr_decoding_choose_default_routines(ctx, 0, &dec);
      if (rv == EXR_ERR_SUCCESS)
        rv = exr_decoding_run(ctx, 0, &dec);
    }
    if (rv != EXR_ERR_SUCCESS) {
      snprintf(what, sizeof what, "corrupt or truncated at line %lld: %s",
               (long long)(y - dw.min.y), m->msg[0] ? m->msg : exr_get_default_error_message(rv));
      st = image_fail(s, im, err, GF_ERR_FORMAT, what);
    }
  }
  if (inited)
    exr_decoding_destroy(ctx, &dec);
  for (size_t i = 0; !st && i < (size_t)w * h * 3; i++)
    if (!isfinite(px[i]) || px[i] < 0) {
      snprintf(what, sizeof what, "pixel (%zu, %zu) is negative or not finite", i / 3 % (size_t)w,
               i / 3 / (size_t)w);
      st = image_fail(s, im, err, GF_ERR_FORMAT, what);
    }
  if (st) {
    free(px);
    return st;
  }
  im->width = (int)w;
  im->height = (int)h;
  im->rgb = px;
  return GF_OK;
}

static gf_status load_one(const scene *s, scene_image *im, gf_error *err) {
  void *data = NULL;
  size_t size = 0;
  gf_error e2 = {0};
  if (gf_read_file(im->path, MAX_IMAGE_BYTES, &data, &size, &e2) != GF_OK)
    return gf_error_set(err, e2.status, "%s:%d: %s", s->path, im->line, e2.message);
  mem_stream m = {data, size, ""};
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = &m;
  init.error_handler_fn = on_error;
  init.read_fn = mem_read;
  init.size_fn = mem_size;
  init.max_image_width = SCENE_MAX_IMAGE_SIDE;
  init.max_image_height = SCENE_MAX_IMAGE_SIDE;
  init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
  exr_context_t ctx = NULL;
  gf_status st;
  static const unsigned char magic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (size < 4 || memcmp(data, magic, 4) != 0) {
    st = image_fail(s, im, err, GF_ERR_FORMAT, "not an OpenEXR file");
  } else if (exr_start_read(&ctx, im->path, &init) != EXR_ERR_SUCCESS) {
    char what[400];
    snprintf(what, sizeof what, "bad OpenEXR header (truncated, corrupt or too large): %s",
             m.msg[0] ? m.msg : "unreadable");
    st = image_fail(s, im, err, GF_ERR_FORMAT, what);
  } else {
    st = decode(s, im, ctx, &m, err);
  }
  if (ctx)
    exr_finish(&ctx);
  gf_free(data);
  return st;
}

gf_status scene_load_images(scene *s, gf_error *err) {
  for (int i = 0; i < s->image_count; i++) {
    if (s->images[i].rgb)
      continue;
    gf_status st = load_one(s, &s->images[i], err);
    if (st)
      return st;
  }
  return GF_OK;
}

/* ---- What both renderers compute ----------------------------------------- */

static double wrap(double x, int n) {
  double f = fmod(x, (double)n);
  return f < 0 ? f + n : f;
}

void scene_image_bilinear(const scene *s, int k, double x, double y, int wrap_y, double out[3]) {
  const scene_image *im = &s->images[k];
  int w = im->width, h = im->height;
  double fx = x - 0.5, fy = y - 0.5;
  double x0f = floor(fx), y0f = floor(fy);
  double tx = fx - x0f, ty = fy - y0f;
  int x0 = (int)wrap(x0f, w), x1 = x0 + 1 == w ? 0 : x0 + 1;
  int y0, y1;
  if (wrap_y) {
    y0 = (int)wrap(y0f, h);
    y1 = y0 + 1 == h ? 0 : y0 + 1;
  } else {
    y0 = y0f < 0 ? 0 : y0f > h - 1 ? h - 1 : (int)y0f;
    y1 = y0f + 1 < 0 ? 0 : y0f + 1 > h - 1 ? h - 1 : (int)y0f + 1;
  }
  const float *p00 = im->rgb + 3 * ((size_t)y0 * w + x0), *p10 = im->rgb + 3 * ((size_t)y0 * w + x1);
  const float *p01 = im->rgb + 3 * ((size_t)y1 * w + x0), *p11 = im->rgb + 3 * ((size_t)y1 * w + x1);
  for (int c = 0; c < 3; c++) {
    double a = p00[c] + (p10[c] - (double)p00[c]) * tx;
    double b = p01[c] + (p11[c] - (double)p01[c]) * tx;
    out[c] = a + (b - a) * ty;
  }
}

void scene_env_color(const scene *s, const double dir[3], double out[3]) {
  const scene_env *e = &s->env;
  double l = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  double d[3] = {dir[0] / l, dir[1] / l, dir[2] / l};
  if (e->kind == SCENE_ENV_COLOR || !(l > 0)) {
    for (int c = 0; c < 3; c++)
      out[c] = s->background[c];
    return;
  }
  if (e->kind == SCENE_ENV_SKY) {
    double y = d[1];
    if (y >= 0) {
      double t = 1 - y, t4 = t * t * t * t;
      for (int c = 0; c < 3; c++)
        out[c] = e->zenith[c] + (e->horizon[c] - (double)e->zenith[c]) * t4;
    } else {
      double g = -4 * y < 1 ? -4 * y : 1, k = g * (2 - g);
      for (int c = 0; c < 3; c++)
        out[c] = e->horizon[c] + (e->ground[c] - (double)e->horizon[c]) * k;
    }
    return;
  }
  /* Lat-long: u = 0.5 looks along -z, u grows towards +x; v = 0 is +y. */
  const scene_image *im = &s->images[e->image];
  double u = atan2(d[0], -d[2]) / (2 * PI) + 0.5 + e->rotate / 360.0;
  double yc = d[1] < -1 ? -1 : d[1] > 1 ? 1 : d[1];
  double v = acos(yc) / PI;
  scene_image_bilinear(s, e->image, u * im->width, v * im->height, 0, out);
  for (int c = 0; c < 3; c++)
    out[c] *= e->intensity;
}

void scene_material_albedo(const scene *s, const scene_material *m, const double p[3],
                           double out[3]) {
  for (int c = 0; c < 3; c++)
    out[c] = m->diffuse[c];
  if (m->texture == SCENE_TEXTURE_CHECKER) {
    /* Squares of side `tile` on the object's x-z plane. */
    double a = floor(p[0] / m->tex_scale) + floor(p[2] / m->tex_scale);
    if (fmod(fabs(a), 2.0) == 1.0)
      for (int c = 0; c < 3; c++)
        out[c] = m->checker[c];
  } else if (m->texture == SCENE_TEXTURE_IMAGE) {
    /* The image repeats every `tile` units along x (across its width) and
     * z (down its rows). */
    const scene_image *im = &s->images[m->image];
    scene_image_bilinear(s, m->image, p[0] / m->tex_scale * im->width,
                         p[2] / m->tex_scale * im->height, 1, out);
  }
}
