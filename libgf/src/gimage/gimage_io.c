/* Geometry images as OpenEXR files (formats/gimage.md), through OpenEXR's C
 * core. Files are encoded into memory and written atomically (gf/io.h), so
 * a half-written image never exists and "-" works on a pipe; they are read
 * from memory, so every offset the decoder follows is checked against the
 * buffer, and sizes are checked against GF_GIMAGE_MAX_SIZE and the file's
 * length before any pixel is allocated. */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

#include "common/exr_io.h"
#include "gf/gimage.h"
#include "gf/io.h"

/* ---- Header ----------------------------------------------------------------- */

/* Starts reading OpenEXR data in memory, its sides (and tiles) at most
 * max_dim. */
static gf_status open_memory(const void *data, size_t size, const char *name, int max_dim,
                             exr_context_t *ctx, gf_exr_stream *in, gf_error *err) {
  static const unsigned char magic[4] = {0x76, 0x2f, 0x31, 0x01};
  if (!data || size < 8 || memcmp(data, magic, 4) != 0)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: not an OpenEXR file", name);
  gf_exr_stream_memory_in(in, data, size);
  exr_result_t rv = gf_exr_start_read(ctx, name, in, max_dim, max_dim);
  if (rv != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: bad OpenEXR header: %s", name, gf_exr_why(in, rv));
  return GF_OK;
}

static int find_channel(const gf_exr_info *info, const char *name) {
  int n = info->channel_count < GF_EXR_MAX_CHANNELS ? info->channel_count : GF_EXR_MAX_CHANNELS;
  for (int i = 0; i < n; i++)
    if (strcmp(info->channels[i], name) == 0)
      return i;
  return -1;
}

static int get_int_attr(exr_context_t ctx, const char *name) {
  int32_t v;
  return exr_attr_get_int(ctx, 0, name, &v) == EXR_ERR_SUCCESS ? v : -1;
}

static gf_status parse_header(exr_context_t ctx, const char *name, gf_exr_info *info,
                              gf_error *err) {
  memset(info, 0, sizeof *info);
  int parts = 0;
  exr_get_count(ctx, &parts);
  if (parts != 1)
    return gf_error_set(err, GF_ERR_UNSUPPORTED, "%s: a multi-part OpenEXR file (%d parts)", name,
                        parts);
  exr_storage_t storage;
  if (exr_get_storage(ctx, 0, &storage) != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: OpenEXR header without a storage type", name);
  if (storage == EXR_STORAGE_DEEP_SCANLINE || storage == EXR_STORAGE_DEEP_TILED)
    return gf_error_set(err, GF_ERR_UNSUPPORTED, "%s: a deep OpenEXR image", name);
  info->tiled = storage == EXR_STORAGE_TILED;
  exr_attr_box2i_t dw;
  if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: OpenEXR header without a data window", name);
  info->width = (int)((int64_t)dw.max.x - dw.min.x + 1);
  info->height = (int)((int64_t)dw.max.y - dw.min.y + 1);
  exr_compression_t comp = EXR_COMPRESSION_NONE;
  exr_get_compression(ctx, 0, &comp);
  info->compression = (int)comp;
  snprintf(info->compression_name, sizeof info->compression_name, "%s",
           gf_exr_compression_name(comp));
  const exr_attr_chlist_t *ch = NULL;
  if (exr_get_channels(ctx, 0, &ch) != EXR_ERR_SUCCESS || !ch)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: OpenEXR header without channels", name);
  info->channel_count = ch->num_channels;
  for (int i = 0; i < ch->num_channels && i < GF_EXR_MAX_CHANNELS; i++) {
    snprintf(info->channels[i], sizeof info->channels[i], "%s",
             ch->entries[i].name.str ? ch->entries[i].name.str : "");
    info->channel_types[i] = (int)ch->entries[i].pixel_type;
  }
  info->is_gimage = find_channel(info, "P.X") >= 0 && find_channel(info, "P.Y") >= 0 &&
                    find_channel(info, "P.Z") >= 0;
  info->has_normals = find_channel(info, "N.X") >= 0 && find_channel(info, "N.Y") >= 0 &&
                      find_channel(info, "N.Z") >= 0;
  info->has_colors =
      find_channel(info, "R") >= 0 && find_channel(info, "G") >= 0 && find_channel(info, "B") >= 0;
  info->gimage_version = get_int_attr(ctx, "gfGimageVersion");
  info->gimage_size = get_int_attr(ctx, "gfSize");
  info->field_n = get_int_attr(ctx, "gfFieldN");
  info->seam_step = get_int_attr(ctx, "gfSeamStep");
  info->seam_aligned = get_int_attr(ctx, "gfSeamAligned");
  exr_attr_v3f_t lo, hi;
  if (exr_attr_get_v3f(ctx, 0, "gfBoundsMin", &lo) == EXR_ERR_SUCCESS &&
      exr_attr_get_v3f(ctx, 0, "gfBoundsMax", &hi) == EXR_ERR_SUCCESS) {
    info->has_bounds = 1;
    for (int k = 0; k < 3; k++)
      info->bounds_min[k] = lo.arr[k], info->bounds_max[k] = hi.arr[k];
  }
  /* -1: present, but not a v3d: readers reject it */
  info->has_origin = gf_exr_get_v3d(ctx, "gfOrigin", info->origin);
  uint64_t h = 0;
  info->has_source_hash = gf_exr_get_hex64(ctx, "gfSourceHash", &h) > 0;
  info->source_hash = info->has_source_hash ? h : 0;
  int32_t len = 0;
  const char *str = NULL;
  if (exr_attr_get_string(ctx, 0, "gfSoftware", &len, &str) == EXR_ERR_SUCCESS && str && len > 0)
    snprintf(info->software, sizeof info->software, "%.*s", (int)len, str);
  return GF_OK;
}

gf_status gf_exr_read_info(const void *data, size_t size, const char *name, gf_exr_info *info,
                           gf_error *err) {
  memset(info, 0, sizeof *info);
  if (!name)
    name = "OpenEXR data";
  exr_context_t ctx = NULL;
  gf_exr_stream in;
  gf_status s = open_memory(data, size, name, 1 << 24, &ctx, &in, err);
  if (s != GF_OK)
    return s;
  s = parse_header(ctx, name, info, err);
  exr_finish(&ctx);
  return s;
}

/* ---- Reading ---------------------------------------------------------------- */

/* The largest ratio of decoded to encoded bytes each lossless compression
 * can reach, with a margin: deflate tops out near 1032:1, OpenEXR's RLE at
 * 64:1 (a 2-byte run of 128), PIZ's Huffman run codes near 410:1. */
static double max_ratio(int compression) {
  switch (compression) {
  case EXR_COMPRESSION_NONE: return 1.0;
  case EXR_COMPRESSION_RLE: return 128.0;
  default: return 2048.0;
  }
}

static const char *const channel_names[9] = {"P.X", "P.Y", "P.Z", "N.X", "N.Y",
                                             "N.Z", "R",   "G",   "B"};

/* What a geometry image's header must hold beyond OpenEXR's own checks,
 * and a bound on its pixels from the file's size. */
static gf_status check_header(exr_context_t ctx, const char *name, size_t size,
                              const gf_exr_info *info, gf_error *err) {
  if (!info->is_gimage)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: not a geometry image: no P.X, P.Y, P.Z channels%s",
                        name, info->field_n >= 0 ? " (it is a geometry field)" : "");
  if (info->tiled)
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "%s: a tiled EXR; geometry images are scanline files", name);
  if (info->gimage_version >= 0 && info->gimage_version / 100 != GF_GIMAGE_FORMAT_VERSION / 100)
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "%s: geometry image format version %d.%d; this libgf reads %d.x", name,
                        info->gimage_version / 100, info->gimage_version % 100,
                        GF_GIMAGE_FORMAT_VERSION / 100);
  if (info->has_origin < 0 ||
      (info->has_origin &&
       !(isfinite(info->origin[0]) && isfinite(info->origin[1]) && isfinite(info->origin[2]))))
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: the gfOrigin attribute must be a v3d of finite values", name);
  if (info->width != info->height || info->width < GF_GIMAGE_MIN_SIZE ||
      info->width > GF_GIMAGE_MAX_SIZE)
    return gf_error_set(err, info->width != info->height ? GF_ERR_FORMAT : GF_ERR_LIMIT,
                        "%s: data window %d x %d: a geometry image is N x N with N in [%d, %d]",
                        name, info->width, info->height, GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE);
  if (info->gimage_size != -1 && info->gimage_size != info->width)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: gfSize %d differs from the data window's side %d",
                        name, info->gimage_size, info->width);
  if (!gf_exr_lossless((exr_compression_t)info->compression))
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "%s: %s compression is lossy; geometry images must be lossless (none, rle, "
                        "zips, zip or piz)",
                        name, info->compression_name);
  int want_n = find_channel(info, "N.X") >= 0 || find_channel(info, "N.Y") >= 0 ||
               find_channel(info, "N.Z") >= 0;
  int want_c =
      find_channel(info, "R") >= 0 || find_channel(info, "G") >= 0 || find_channel(info, "B") >= 0;
  if ((want_n && !info->has_normals) || (want_c && !info->has_colors))
    return gf_error_set(err, GF_ERR_FORMAT, "%s: incomplete %s channels", name,
                        want_n && !info->has_normals ? "N.X N.Y N.Z" : "R G B");
  const uint32_t n = (uint32_t)info->width;
  /* Every channel the file holds is decoded: bound them all. */
  double raw = 0;
  {
    const exr_attr_chlist_t *ch = NULL;
    exr_get_channels(ctx, 0, &ch);
    for (int i = 0; i < ch->num_channels; i++) {
      if (ch->entries[i].x_sampling != 1 || ch->entries[i].y_sampling != 1)
        return gf_error_set(err, GF_ERR_UNSUPPORTED, "%s: channel %s is subsampled", name,
                            ch->entries[i].name.str);

      raw += (double)n * n * (ch->entries[i].pixel_type == EXR_PIXEL_HALF ? 2 : 4);
      for (int k = 0; k < 9; k++)
        if (ch->entries[i].name.str && strcmp(ch->entries[i].name.str, channel_names[k]) == 0 &&
            ch->entries[i].pixel_type != EXR_PIXEL_FLOAT &&
            ch->entries[i].pixel_type != EXR_PIXEL_HALF)
          return gf_error_set(err, GF_ERR_FORMAT, "%s: channel %s is not FLOAT or HALF", name,
                              channel_names[k]);
    }
  }
  if (raw > (double)size * max_ratio(info->compression))
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: %u x %u pixels of %d channels cannot fit in %zu bytes of %s data "
                        "(truncated or corrupt)",
                        name, n, n, info->channel_count, size, info->compression_name);

  return GF_OK;
}

/* Decodes every chunk into g's arrays (channels it lacks are skipped). */
static gf_status decode_pixels(exr_context_t ctx, const char *name, const gf_exr_stream *in,
                               gf_gimage *g, gf_error *err) {
  const uint32_t n = g->size;
  gf_status s = GF_OK;
  exr_result_t rv = EXR_ERR_SUCCESS;
  exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
  int dec_inited = 0;
  exr_attr_box2i_t dw;
  exr_get_data_window(ctx, 0, &dw);
  int32_t lines = 0;
  if (exr_get_scanlines_per_chunk(ctx, 0, &lines) != EXR_ERR_SUCCESS || lines < 1)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: bad scanlines per chunk", name);
  for (int64_t y = dw.min.y; y <= dw.max.y; y += lines) {
    exr_chunk_info_t ci;
    rv = exr_read_scanline_chunk_info(ctx, 0, (int)y, &ci);
    if (rv == EXR_ERR_SUCCESS)
      rv = dec_inited ? exr_decoding_update(ctx, 0, &ci, &dec)
                      : exr_decoding_initialize(ctx, 0, &ci, &dec);
    if (rv != EXR_ERR_SUCCESS) {
      s = gf_error_set(err, GF_ERR_FORMAT, "%s: corrupt or truncated chunk at line %" PRId64 ": %s",
                       name, y - dw.min.y, gf_exr_why(in, rv));
      break;
    }
    int first = !dec_inited;
    dec_inited = 1;
    size_t row0 = (size_t)(ci.start_y - dw.min.y);
    for (int c = 0; c < dec.channel_count; c++) {
      exr_coding_channel_info_t *cc = &dec.channels[c];
      float *dst = NULL;
      for (int k = 0; k < 9; k++)
        if (strcmp(cc->channel_name, channel_names[k]) == 0) {
          float *base = k < 3 ? g->positions : k < 6 ? g->normals : g->colors;
          if (base)
            dst = base + 3 * row0 * n + (k % 3);
        }
      gf_exr_channel_floats(cc, 1, dst, 3 * sizeof(float), (int32_t)(3 * sizeof(float) * n));
    }
    if (first) {
      rv = exr_decoding_choose_default_routines(ctx, 0, &dec);
      if (rv != EXR_ERR_SUCCESS) {
        s = gf_error_set(err, GF_ERR_UNSUPPORTED, "%s: cannot decode: %s", name,
                         gf_exr_why(in, rv));
        break;
      }
    }
    rv = exr_decoding_run(ctx, 0, &dec);
    if (rv != EXR_ERR_SUCCESS) {
      s = gf_error_set(err, GF_ERR_FORMAT, "%s: corrupt or truncated chunk at line %" PRId64 ": %s",
                       name, y - dw.min.y, gf_exr_why(in, rv));
      break;
    }
  }
  if (dec_inited)
    exr_decoding_destroy(ctx, &dec);
  return s;
}

/* Positions, normals and colours must be finite: the first pixel that is not. */
static gf_status check_finite(const gf_gimage *g, const char *name, gf_error *err) {
  const uint32_t n = g->size;
  {
    size_t np = (size_t)n * n;
    const float *arrays[3] = {g->positions, g->normals, g->colors};
    static const char *what[3] = {"position", "normal", "color"};
    for (int a = 0; a < 3; a++) {
      if (!arrays[a])
        continue;
      for (size_t i = 0; i < 3 * np; i++)
        if (!isfinite(arrays[a][i])) {
          size_t p = i / 3;
          return gf_error_set(err, GF_ERR_INVALID, "%s: pixel (%zu, %zu) has a NaN or infinite %s",
                              name, p % n, p / n, what[a]);
        }
    }
  }
  return GF_OK;
}

gf_status gf_gimage_read_memory(const void *data, size_t size, const char *name, gf_gimage **out,
                                gf_error *err) {
  *out = NULL;
  if (!name)
    name = "geometry image";
  exr_context_t ctx = NULL;
  gf_exr_stream in;
  gf_status s = open_memory(data, size, name, GF_GIMAGE_MAX_SIZE, &ctx, &in, err);
  if (s != GF_OK)
    return s;
  gf_exr_info info;
  gf_gimage *g = NULL;
  if ((s = parse_header(ctx, name, &info, err)) != GF_OK ||
      (s = check_header(ctx, name, size, &info, err)) != GF_OK)
    goto fail;
  s = gf_gimage_create(
      (uint32_t)info.width,
      (info.has_normals ? GF_MESH_NORMAL : 0) | (info.has_colors ? GF_MESH_COLOR : 0), &g, err);
  if (s != GF_OK || (s = decode_pixels(ctx, name, &in, g, err)) != GF_OK)
    goto fail;
  exr_finish(&ctx);
  if ((s = check_finite(g, name, err)) != GF_OK)
    goto fail;
  gf_gimage_update_bounds(g);
  g->source_hash = info.has_source_hash ? info.source_hash : 0;
  for (int k = 0; k < 3; k++)
    g->origin[k] = info.has_origin ? info.origin[k] : 0;
  *out = g;
  return GF_OK;
fail:
  exr_finish(&ctx);
  gf_gimage_free(g);
  return s;
}

gf_status gf_gimage_read(const char *path, gf_gimage **out, gf_error *err) {
  *out = NULL;
  void *data = NULL;
  size_t size = 0;
  /* 36 bytes a pixel at most, uncompressed, plus the header. */
  size_t cap = (size_t)GF_GIMAGE_MAX_SIZE * GF_GIMAGE_MAX_SIZE * 36 + (1u << 20);
  gf_status s = gf_read_file(path, cap, &data, &size, err);
  if (s)
    return s;
  const char *name = strcmp(path, "-") == 0 ? "standard input" : path;
  s = gf_gimage_read_memory(data, size, name, out, err);
  gf_free(data);
  return s;
}

/* ---- Writing ---------------------------------------------------------------- */

gf_status gf_gimage_write(const char *path, const gf_gimage *g,
                          const gf_gimage_write_options *options, gf_error *err) {
  gf_gimage_write_options opt = {0};
  if (options)
    opt = *options;
  if (!g || g->size < GF_GIMAGE_MIN_SIZE || g->size > GF_GIMAGE_MAX_SIZE || !g->positions)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_gimage_write: no image");
  static const exr_compression_t comp_of[] = {EXR_COMPRESSION_ZIP,  EXR_COMPRESSION_NONE,
                                              EXR_COMPRESSION_RLE,  EXR_COMPRESSION_ZIPS,
                                              EXR_COMPRESSION_ZIP,  EXR_COMPRESSION_PIZ};
  if ((unsigned)opt.compression >= sizeof comp_of / sizeof *comp_of)
    return gf_error_set(err, GF_ERR_ARGUMENT, "unknown geometry image compression %d",
                        (int)opt.compression);
  const char *name = strcmp(path, "-") == 0 ? "standard output" : path;
  uint32_t n = g->size;
  gf_exr_stream mo;
  gf_exr_stream_out(&mo, -1); /* encoded in memory: no file until it all worked */
  exr_context_t ctx = NULL;
  exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
  int enc_inited = 0;
  int part = 0;
  exr_result_t rv = gf_exr_start_write(&ctx, name, &mo, 0);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_add_part(ctx, "gimage", EXR_STORAGE_SCANLINE, &part);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_initialize_required_attr_simple(ctx, part, (int32_t)n, (int32_t)n,
                                             comp_of[opt.compression]);
  const float *src[9];
  int nch = 0;
  for (int k = 0; k < 9 && rv == EXR_ERR_SUCCESS; k++) {
    const float *base = k < 3 ? g->positions : k < 6 ? g->normals : g->colors;
    src[k] = base ? base + (k % 3) : NULL;
    if (!base)
      continue;
    nch++;
    int r = exr_add_channel(ctx, part, channel_names[k], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR,
                            1, 1);
    if (r != EXR_ERR_SUCCESS)
      rv = r;
  }
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfGimageVersion", GF_GIMAGE_FORMAT_VERSION);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfSize", (int32_t)n);
  if (rv == EXR_ERR_SUCCESS) {
    gf_gimage tmp = *g;
    gf_gimage_update_bounds(&tmp); /* from the float positions, so exact as v3f */
    const float lo[3] = {(float)tmp.bbox_min[0], (float)tmp.bbox_min[1], (float)tmp.bbox_min[2]};
    const float hi[3] = {(float)tmp.bbox_max[0], (float)tmp.bbox_max[1], (float)tmp.bbox_max[2]};
    rv = gf_exr_set_v3f(ctx, part, "gfBoundsMin", lo);
    if (rv == EXR_ERR_SUCCESS)
      rv = gf_exr_set_v3f(ctx, part, "gfBoundsMax", hi);
  }
  if (rv == EXR_ERR_SUCCESS)
    rv = gf_exr_set_v3d(ctx, part, "gfOrigin", g->origin);
  if (rv == EXR_ERR_SUCCESS)
    rv = gf_exr_set_hex64(ctx, part, "gfSourceHash", g->source_hash);
  if (rv == EXR_ERR_SUCCESS) {
    char sw[128];
    snprintf(sw, sizeof sw, "%s", opt.software ? opt.software : "libgf " GF_VERSION_STRING);
    rv = exr_attr_set_string(ctx, part, "gfSoftware", sw);
  }
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfSeamStep", (int32_t)opt.seam_step);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfSeamAligned", opt.seam_aligned ? 1 : 0);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_write_header(ctx);
  int32_t lines = 1;
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_get_scanlines_per_chunk(ctx, part, &lines);
  for (uint32_t y = 0; rv == EXR_ERR_SUCCESS && y < n; y += (uint32_t)lines) {
    exr_chunk_info_t ci;
    rv = exr_write_scanline_chunk_info(ctx, part, (int)y, &ci);
    if (rv != EXR_ERR_SUCCESS)
      break;
    rv = enc_inited ? exr_encoding_update(ctx, part, &ci, &enc)
                    : exr_encoding_initialize(ctx, part, &ci, &enc);
    if (rv != EXR_ERR_SUCCESS)
      break;
    int first = !enc_inited;
    enc_inited = 1;
    for (int c = 0; c < enc.channel_count; c++) {
      exr_coding_channel_info_t *cc = &enc.channels[c];
      const float *from = NULL;
      for (int k = 0; k < 9; k++)
        if (src[k] && strcmp(cc->channel_name, channel_names[k]) == 0)
          from = src[k] + 3 * (size_t)y * n;
      gf_exr_channel_floats(cc, 0, (void *)from, 3 * sizeof(float),
                            (int32_t)(3 * sizeof(float) * n));
    }
    if (first)
      rv = exr_encoding_choose_default_routines(ctx, part, &enc);
    if (rv == EXR_ERR_SUCCESS)
      rv = exr_encoding_run(ctx, part, &enc);
  }
  if (enc_inited)
    exr_encoding_destroy(ctx, &enc);
  exr_result_t fr = exr_finish(&ctx);
  if (rv == EXR_ERR_SUCCESS)
    rv = fr;
  (void)nch;
  if (rv != EXR_ERR_SUCCESS || mo.failed) {
    gf_exr_stream_free(&mo);
    return gf_error_set(err, mo.failed ? GF_ERR_NOMEM : GF_ERR_INTERNAL,
                        "%s: cannot encode the geometry image: %s", name,
                        mo.failed ? "out of memory" : gf_exr_why(&mo, rv));
  }
  gf_atomic_file *f = NULL;
  FILE *fp = NULL;
  gf_status s = gf_atomic_open(path, &f, &fp, err);
  if (s) {
    gf_exr_stream_free(&mo);
    return s;
  }
  errno = 0;
  if (fwrite(mo.buf, 1, mo.len, fp) != mo.len) {
    int e = errno;
    gf_exr_stream_free(&mo);
    gf_atomic_abort(f);
    return gf_error_set(err, GF_ERR_IO, "%s: write failed: %s", name,
                        e ? strerror(e) : "short write");
  }
  gf_exr_stream_free(&mo);
  return gf_atomic_commit(f, err);
}
