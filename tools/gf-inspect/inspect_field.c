/* gf-inspect on geometry fields (formats/field.md): the header, the checks
 * the reader makes (every entry a uv in [0,1]^2 or a miss, same-face pairs
 * missing), how much of the table hits, per face of the row's sample, and
 * --png pictures of rows or of the whole table. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/field.h"
#include "inspect.h"
#include "png_write.h"

static const char *face_names[6] = {"-X", "+X", "-Y", "+Y", "-Z", "+Z"};

static const char *compression_name(int c) {
  static const char *names[] = {"none", "rle", "zips", "zip", "piz"};
  return c >= 0 && c < 5 ? names[c] : "other";
}

/* A hit as a colour: u red, v green; misses black, same-face pairs (which
 * are misses by definition) dark grey. */
static void entry_rgb(const float *e, int same_face, uint8_t *rgb) {
  if (e[0] == GF_FIELD_MISS) {
    rgb[0] = rgb[1] = rgb[2] = same_face ? 48 : 0;
    return;
  }
  rgb[0] = tool_srgb8(e[0]);
  rgb[1] = tool_srgb8(e[1]);
  rgb[2] = tool_srgb8(0.25);
}

/* --rows A:B: one strip per row, its 6 n x n face tiles side by side in
 * face order (tile pixel (c, r) = column sample r n + c of that face).
 * Without --rows: the whole table, entry (i, j) at pixel (j, i), every k-th
 * entry when the table is wider than 8192. */
static int write_png(const char *path, const gf_field *f, const char *out, int rows_given) {
  gf_error err = {0};
  const uint32_t n = f->n, nn = n * n, S = f->samples;
  uint32_t w, h, step = 1;
  if (rows_given) {
    w = 6 * n;
    h = (f->row_end - f->row_begin) * n;
    const uint32_t most = 65535 - 2 * TOOL_PNG_LEGEND_HEIGHT; /* the legend under it */
    if (h > most) {
      tool_error("%s: --png of %u rows is %u pixels tall (at most %u rows for n = %u)", path,
                 f->row_end - f->row_begin, h, most / n, n);
      return TOOL_EXIT_FAILURE;
    }
  } else {
    while ((S + step - 1) / step > 8192)
      step++;
    w = (S + step - 1) / step;
    h = (f->row_end - f->row_begin + step - 1) / step;
  }
  uint8_t *rgb = malloc((size_t)w * h * 3);
  if (!rgb) {
    tool_error("%s: out of memory for a %ux%u picture", path, w, h);
    return TOOL_EXIT_FAILURE;
  }
  for (uint32_t y = 0; y < h; y++)
    for (uint32_t x = 0; x < w; x++) {
      uint32_t i, j;
      if (rows_given) {
        i = f->row_begin + y / n;
        uint32_t face = x / n, c = x % n, r = y % n;
        j = face * nn + r * n + c;
      } else {
        i = f->row_begin + y * step;
        j = x * step;
      }
      entry_rgb(gf_field_entry(f, i, j), i / nn == j / nn, &rgb[3 * ((size_t)y * w + x)]);
    }
  static const tool_png_channel legend[2] = {{"u", 0, 1, 0, 1}, {"v", 1, 1, 0, 1}};
  gf_status s = tool_png_write_channels(out, w, h, rgb, 3 * (size_t)w, "field entry (uv) as RGB",
                                        2, legend, "miss black, same-face pair grey", &err);
  free(rgb);
  if (s != GF_OK)
    return tool_fail(&err);
  return TOOL_EXIT_OK;
}

static int parse_rows(const char *path, const char *v, const gf_field_info *h, uint32_t *a,
                      uint32_t *b) {
  char *end = NULL;
  unsigned long x = strtoul(v, &end, 10), y;
  if (end == v || *end != ':')
    goto bad;
  const char *second = end + 1;
  y = strtoul(second, &end, 10);
  if (end == second || *end)
    goto bad;
  if (x >= y || x < h->row_begin || y > h->row_end) {
    tool_error("%s: --rows %s is not within the file's rows %u:%u", path, v, h->row_begin,
               h->row_end);
    return 0;
  }
  *a = (uint32_t)x;
  *b = (uint32_t)y;
  return 1;
bad:
  tool_error("%s: --rows '%s' is not A:B", path, v);
  return 0;
}

/* A libgf failure, naming standard input where the file is its copy. */
static int fail(gf_error *err) {
  tool_rename_stdin(err);
  return tool_fail(err);
}

int inspect_field_exr(const char *file, const char *shown, const inspect_options *o) {
  gf_error err = {0};
  gf_field_info h;
  const char *path = tool_input_name(shown);
  if (gf_field_read_info(file, &h, &err) != GF_OK)
    return fail(&err);
  gf_field_read_options ro = {0};
  ro.threads = tool_threads(o->args);
  if (o->png && o->rows && !parse_rows(path, o->rows, &h, &ro.row_begin, &ro.row_end))
    return TOOL_EXIT_FAILURE;
  gf_field *f = NULL;
  if (gf_field_read(file, &ro, &f, &err) != GF_OK)
    return fail(&err);

  const uint32_t nn = f->n * f->n, S = f->samples;
  uint64_t hits = 0, face_hits[6] = {0}, face_rows[6] = {0};
  for (uint32_t i = f->row_begin; i < f->row_end; i++) {
    const uint32_t face = i / nn;
    const float *row = gf_field_entry(f, i, 0);
    uint64_t k = 0;
    for (uint32_t j = 0; j < S; j++)
      k += row[2 * j] != GF_FIELD_MISS;
    hits += k;
    face_hits[face] += k;
    face_rows[face]++;
  }
  const uint64_t entries = (uint64_t)(f->row_end - f->row_begin) * S;
  const double valid = entries ? (double)hits / (double)entries : 0;
  double coverage[6];
  for (int k = 0; k < 6; k++)
    coverage[k] = face_rows[k] ? (double)face_hits[k] / ((double)face_rows[k] * 5.0 * nn) : 0;

  if (o->json) {
    tool_json j;
    json_begin(&j, stdout, 0);
    json_object_begin(&j);
    json_key(&j, "file"), json_string(&j, shown);
    json_key(&j, "kind"), json_string(&j, "field");
    json_format_version(&j, h.version / 100, h.version % 100);
    json_key(&j, "n"), json_uint(&j, f->n);
    json_key(&j, "samples"), json_uint(&j, S);
    json_key(&j, "rows");
    json_array_begin(&j);
    json_uint(&j, f->row_begin);
    json_uint(&j, f->row_end);
    json_array_end(&j);
    json_key(&j, "complete"), json_bool(&j, h.row_begin == 0 && h.row_end == S);
    const double bmin[3] = {f->box_min[0], f->box_min[1], f->box_min[2]};
    const double bmax[3] = {f->box_max[0], f->box_max[1], f->box_max[2]};
    json_key(&j, "box_min"), json_doubles(&j, bmin, 3);
    json_key(&j, "box_max"), json_doubles(&j, bmax, 3);
    json_key(&j, "origin"), json_doubles(&j, f->origin, 3);
    json_key(&j, "gimage_size"), json_uint(&j, f->gimage_size);
    char hash[17];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)f->gimage_hash);
    json_key(&j, "gimage_hash"), json_string(&j, hash);
    json_key(&j, "compression"), json_string(&j, compression_name(h.compression));
    json_key(&j, "entries"), json_uint(&j, entries);
    json_key(&j, "hits"), json_uint(&j, hits);
    json_key(&j, "valid_fraction"), json_double(&j, valid);
    json_key(&j, "coverage");
    json_object_begin(&j);
    for (int k = 0; k < 6; k++) {
      json_key(&j, face_names[k]);
      if (face_rows[k])
        json_double(&j, coverage[k]);
      else
        json_null(&j);
    }
    json_object_end(&j);
    json_object_end(&j);
    json_end(&j);
  } else if (!o->args->quiet) {
    FILE *out = INSPECT_OUT;
    fprintf(out, "%s: geometry field (format %d.%d)\n", path, h.version / 100, h.version % 100);
    fprintf(out, "  n                %u (%u x %u entries)\n", f->n, S, S);
    fprintf(out, "  rows             %u:%u%s\n", f->row_begin, f->row_end,
           h.row_begin == 0 && h.row_end == S ? "" : " (a band)");
    fprintf(out, "  box              [%.9g %.9g %.9g] .. [%.9g %.9g %.9g] (relative to the origin)\n",
           f->box_min[0], f->box_min[1], f->box_min[2], f->box_max[0], f->box_max[1],
           f->box_max[2]);
    fprintf(out, "  origin           %.17g %.17g %.17g\n", f->origin[0], f->origin[1], f->origin[2]);
    fprintf(out, "  geometry image   %u x %u, hash %016llx\n", f->gimage_size, f->gimage_size,
           (unsigned long long)f->gimage_hash);
    fprintf(out, "  compression      %s\n", compression_name(h.compression));
    fprintf(out, "  valid fraction   %.4f (%llu of %llu entries hit)\n", valid, (unsigned long long)hits,
           (unsigned long long)entries);
    fprintf(out, "  coverage         ");
    for (int k = 0; k < 6; k++) {
      if (face_rows[k])
        fprintf(out, "%s %.4f%s", face_names[k], coverage[k], k < 5 ? "  " : "");
      else
        fprintf(out, "%s -%s", face_names[k], k < 5 ? "  " : "");
    }
    fprintf(out, "\n");
  }
  int rc = TOOL_EXIT_OK;
  if (o->png)
    rc = write_png(path, f, o->png, o->rows != NULL);
  gf_field_free(f);
  return rc;
}
