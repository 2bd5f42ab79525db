/* The header of a geometry field file (formats/field.md): what a reader
 * checks, what the writer puts there. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "field_internal.h"
#include "gf/io.h"

#define ZIP_LEVEL 1 /* zlib's fastest: ZIP already costs five times RLE's writing time */

exr_compression_t field_exr_compression(gf_field_compression c) {
  switch (c) {
  case GF_FIELD_COMPRESSION_NONE: return EXR_COMPRESSION_NONE;
  case GF_FIELD_COMPRESSION_ZIPS: return EXR_COMPRESSION_ZIPS;
  case GF_FIELD_COMPRESSION_ZIP: return EXR_COMPRESSION_ZIP;
  case GF_FIELD_COMPRESSION_PIZ: return EXR_COMPRESSION_PIZ;
  case GF_FIELD_COMPRESSION_RLE:
  case GF_FIELD_COMPRESSION_DEFAULT:
  default: return EXR_COMPRESSION_RLE;
  }
}

gf_status field_header_read(exr_context_t ctx, const char *path, const gf_exr_stream *io,
                            gf_field_info *info, gf_error *err) {
  memset(info, 0, sizeof *info);
  int parts = 0;
  exr_storage_t storage;
  if (exr_get_count(ctx, &parts) != EXR_ERR_SUCCESS || parts != 1)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: a field file has exactly one part (found %d)",
                        path, parts);
  if (exr_get_storage(ctx, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: not a scanline EXR (a field must be one)", path);
  int32_t version = 0, n = 0, gsize = 0;
  if (exr_attr_get_int(ctx, 0, "gfFieldVersion", &version) != EXR_ERR_SUCCESS ||
      exr_attr_get_int(ctx, 0, "gfFieldN", &n) != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: not a geometry field (no int attributes gfFieldVersion, gfFieldN)",
                        path);
  if (version / 100 != GF_FIELD_FORMAT_VERSION / 100)
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "%s: field format version %d.%d (this build reads major version %d)", path,
                        version / 100, version % 100, GF_FIELD_FORMAT_VERSION / 100);
  if (n < GF_FIELD_MIN_N || n > GF_FIELD_MAX_N)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: gfFieldN = %d is out of range [%d, %d]", path, n,
                        GF_FIELD_MIN_N, GF_FIELD_MAX_N);
  const int32_t S = 6 * n * n;
  exr_attr_v3f_t bmin, bmax;
  if (exr_attr_get_v3f(ctx, 0, "gfBoxMin", &bmin) != EXR_ERR_SUCCESS ||
      exr_attr_get_v3f(ctx, 0, "gfBoxMax", &bmax) != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: no v3f attributes gfBoxMin and gfBoxMax", path);
  const float lo[3] = {bmin.x, bmin.y, bmin.z}, hi[3] = {bmax.x, bmax.y, bmax.z};
  for (int k = 0; k < 3; k++)
    if (!isfinite(lo[k]) || !isfinite(hi[k]) || !(lo[k] < hi[k]))
      return gf_error_set(err, GF_ERR_FORMAT,
                          "%s: gfBoxMin/gfBoxMax is not a finite box of positive size", path);
  double origin[3] = {0, 0, 0};
  const int has_origin = gf_exr_get_v3d(ctx, "gfOrigin", origin);
  if (has_origin < 0)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: gfOrigin must be a v3d attribute", path);
  if (has_origin && (!isfinite(origin[0]) || !isfinite(origin[1]) || !isfinite(origin[2])))
    return gf_error_set(err, GF_ERR_FORMAT, "%s: gfOrigin is not finite", path);
  if (exr_attr_get_int(ctx, 0, "gfGimageSize", &gsize) != EXR_ERR_SUCCESS ||
      gsize < GF_GIMAGE_MIN_SIZE || gsize > GF_GIMAGE_MAX_SIZE)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: no valid int attribute gfGimageSize", path);
  uint64_t hash = 0;
  const int has_hash = gf_exr_get_hex64(ctx, "gfGimageHash", &hash);
  if (has_hash == 0)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: no 16-digit string attribute gfGimageHash", path);
  if (has_hash < 0)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: gfGimageHash is not lowercase hex", path);
  const exr_attr_chlist_t *ch = NULL;
  if (exr_get_channels(ctx, 0, &ch) != EXR_ERR_SUCCESS || !ch || ch->num_channels != 2)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: a field has exactly the channels U and V", path);
  for (int c = 0; c < 2; c++) {
    const exr_attr_chlist_entry_t *e = &ch->entries[c];
    const char *want = c == 0 ? "U" : "V"; /* OpenEXR keeps channels sorted by name */
    if (!e->name.str || strcmp(e->name.str, want) != 0 || e->pixel_type != EXR_PIXEL_FLOAT ||
        e->x_sampling != 1 || e->y_sampling != 1)
      return gf_error_set(err, GF_ERR_FORMAT,
                          "%s: a field has exactly the channels U and V, FLOAT, unsampled", path);
  }
  exr_attr_box2i_t dw, disp;
  if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS ||
      exr_get_display_window(ctx, 0, &disp) != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: windows: %s", path,
                        gf_exr_why(io, EXR_ERR_MISSING_REQ_ATTR));
  if (disp.min.x != 0 || disp.min.y != 0 || disp.max.x != S - 1 || disp.max.y != S - 1)
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: the display window must be (0,0)-(%d,%d) for n = %d", path, S - 1,
                        S - 1, n);
  if (dw.min.x != 0 || dw.max.x != S - 1 || dw.min.y < 0 || dw.max.y > S - 1 || dw.min.y > dw.max.y)
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: the data window must be whole rows of the %dx%d table", path, S, S);
  exr_compression_t comp;
  if (exr_get_compression(ctx, 0, &comp) != EXR_ERR_SUCCESS || !gf_exr_lossless(comp))
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: a field must use a lossless compression (none, rle, zips, zip, piz)",
                        path);
  exr_lineorder_t lo_order;
  if (exr_get_lineorder(ctx, 0, &lo_order) != EXR_ERR_SUCCESS ||
      lo_order != EXR_LINEORDER_INCREASING_Y)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: a field's line order is INCREASING_Y", path);
  info->version = version;
  info->n = (uint32_t)n;
  info->samples = (uint32_t)S;
  info->row_begin = (uint32_t)dw.min.y;
  info->row_end = (uint32_t)dw.max.y + 1;
  memcpy(info->box_min, lo, sizeof lo);
  memcpy(info->box_max, hi, sizeof hi);
  memcpy(info->origin, origin, sizeof origin);
  info->gimage_size = (uint32_t)gsize;
  info->gimage_hash = hash;
  info->compression = (int)comp;
  return GF_OK;
}

exr_result_t field_header_write(exr_context_t ctx, const gf_field_info *h, exr_compression_t comp,
                                int32_t *lines) {
  const int32_t S = (int32_t)h->samples;
  int part = 0;
  char software[64];
  snprintf(software, sizeof software, "gf-field %s", gf_version());
  exr_attr_box2i_t dw;
  dw.min.x = 0;
  dw.min.y = (int32_t)h->row_begin;
  dw.max.x = S - 1;
  dw.max.y = (int32_t)h->row_end - 1;
  exr_result_t rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_initialize_required_attr_simple(ctx, part, S, S, comp);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_set_data_window(ctx, part, &dw);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_add_channel(ctx, part, "U", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_add_channel(ctx, part, "V", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
  if (rv == EXR_ERR_SUCCESS && (comp == EXR_COMPRESSION_ZIP || comp == EXR_COMPRESSION_ZIPS))
    rv = exr_set_zip_compression_level(ctx, part, ZIP_LEVEL);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfFieldVersion", GF_FIELD_FORMAT_VERSION);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfFieldN", (int32_t)h->n);
  if (rv == EXR_ERR_SUCCESS)
    rv = gf_exr_set_v3f(ctx, part, "gfBoxMin", h->box_min);
  if (rv == EXR_ERR_SUCCESS)
    rv = gf_exr_set_v3f(ctx, part, "gfBoxMax", h->box_max);
  if (rv == EXR_ERR_SUCCESS)
    rv = gf_exr_set_v3d(ctx, part, "gfOrigin", h->origin);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfGimageSize", (int32_t)h->gimage_size);
  if (rv == EXR_ERR_SUCCESS)
    rv = gf_exr_set_hex64(ctx, part, "gfGimageHash", h->gimage_hash);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_string(ctx, part, "gfSoftware", software);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_write_header(ctx);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_get_scanlines_per_chunk(ctx, part, lines);
  return rv;
}
