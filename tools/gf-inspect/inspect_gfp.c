/* gf-inspect on .gfp files: validate (every checksum and size, as
 * formats/gfp.md states them) and summarize; --trace reads rays on standard
 * input and traces each through the file's field with libgf's lookup, the
 * debugging tool for reflections. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/pack.h"
#include "gf/trace.h"
#include "inspect.h"
#include "png_write.h"
#include "tool.h"

/* GL_MAX_TEXTURE_SIZE of the drivers gf-view is tested on (llvmpipe). */
#define TYPICAL_MAX_TEXTURE 16384

static const char *compression_name(uint32_t c) {
  return c == GF_PACK_ZSTD ? "zstd" : c == GF_PACK_STORED ? "stored" : "unknown";
}

/* The dense table's section, or the sparse one's tiles (formats/gfp.md 1.2:
 * every hit lies in a stored tile, past the table only misses). */
static const gf_pack_section *field_section(const gf_pack *p) {
  const gf_pack_section *s = gf_pack_find(p, GF_PACK_FIELD_UV);
  return s ? s : gf_pack_find(p, GF_PACK_FIELD_TILES);
}

static uint64_t field_hits(const gf_pack *p) {
  const gf_pack_section *s = field_section(p);
  if (!s || !s->data)
    return 0;
  uint64_t hits = 0, entries = (uint64_t)s->width * s->height;
  const unsigned char *d = s->data;
  for (uint64_t e = 0; e < entries; e++) {
    if (s->encoding == GF_PACK_UV16)
      hits += !(d[4 * e] == 0xFF && d[4 * e + 1] == 0xFF);
    else
      hits += !(d[8 * e + 3] & 0x80); /* the sign bit of the little-endian float U */
  }
  return hits;
}

static void print_json(const char *path, const gf_pack *p) {
  tool_json j;
  json_begin(&j, stdout, 0);
  json_object_begin(&j);
  json_key(&j, "file"), json_string(&j, path);
  json_key(&j, "kind"), json_string(&j, "gfp");
  json_format_version(&j, (int)p->version_major, (int)p->version_minor);
  json_key(&j, "n"), json_uint(&j, p->n);
  json_key(&j, "samples"), json_uint(&j, 6ull * p->n * p->n);
  json_key(&j, "gimage_size"), json_uint(&j, p->gimage_size);
  json_key(&j, "box_min"), json_doubles(&j, p->box_min, 3);
  json_key(&j, "box_max"), json_doubles(&j, p->box_max, 3);
  json_key(&j, "bounds_min"), json_doubles(&j, p->bounds_min, 3);
  json_key(&j, "bounds_max"), json_doubles(&j, p->bounds_max, 3);
  json_key(&j, "origin"), json_doubles(&j, p->origin, 3);
  char hash[24];
  snprintf(hash, sizeof hash, "%016llx", (unsigned long long)p->source_hash);
  json_key(&j, "source_hash"), json_string(&j, hash);
  uint64_t entries = 36ull * p->n * p->n * p->n * p->n;
  json_key(&j, "valid_fraction"), json_double(&j, entries ? (double)field_hits(p) / entries : 0);
  const gf_pack_section *fs = field_section(p);
  json_key(&j, "quantized"), json_bool(&j, fs && fs->encoding != GF_PACK_FLOAT32);
  json_key(&j, "has_field"), json_bool(&j, gf_pack_has_field(p));
  json_key(&j, "sparse"), json_bool(&j, gf_pack_field_is_sparse(p));
  const gf_pack_section *ix = gf_pack_find(p, GF_PACK_FIELD_INDEX);
  json_key(&j, "tiles"), json_uint(&j, ix ? (uint64_t)ix->width * ix->height : 0);
  json_key(&j, "tiles_stored"), json_uint(&j, ix ? fs->height : 0);
  json_key(&j, "has_normals"), json_bool(&j, gf_pack_find(p, GF_PACK_NORMALS) != NULL);
  json_key(&j, "has_colors"), json_bool(&j, gf_pack_find(p, GF_PACK_COLORS) != NULL);
  json_key(&j, "field_texture_fits_16384"),
      json_bool(&j, 6ull * p->n * p->n <= TYPICAL_MAX_TEXTURE);
  json_key(&j, "sections");
  json_array_begin(&j);
  uint64_t raw = 0;
  for (uint32_t i = 0; i < p->section_count; i++) {
    const gf_pack_section *s = &p->sections[i];
    raw += s->raw_size;
    json_object_begin(&j);
    json_key(&j, "kind"), json_string(&j, gf_pack_kind_name(s->kind));
    json_key(&j, "encoding"), json_string(&j, gf_pack_encoding_name(s->encoding));
    json_key(&j, "compression"), json_string(&j, compression_name(s->compression));
    json_key(&j, "width"), json_uint(&j, s->width);
    json_key(&j, "height"), json_uint(&j, s->height);
    json_key(&j, "components"), json_uint(&j, s->components);
    json_key(&j, "component_bytes"), json_uint(&j, s->component_bytes);
    json_key(&j, "offset"), json_uint(&j, s->offset);
    json_key(&j, "stored_bytes"), json_uint(&j, s->stored_size);
    json_key(&j, "raw_bytes"), json_uint(&j, s->raw_size);
    json_object_end(&j);
  }
  json_array_end(&j);
  json_key(&j, "bytes"), json_uint(&j, p->file_size);
  json_key(&j, "raw_bytes"), json_uint(&j, raw);
  json_object_end(&j);
  json_end(&j);
}

static void print_human(const char *path, const gf_pack *p) {
  FILE *out = INSPECT_OUT;
  uint64_t S = 6ull * p->n * p->n, entries = S * S;
  fprintf(out, "%s: .gfp %u.%u, field n = %u (%llu samples, %llux%llu entries), geometry image %ux%u\n",
         path, p->version_major, p->version_minor, p->n, (unsigned long long)S,
         (unsigned long long)S, (unsigned long long)S, p->gimage_size, p->gimage_size);
  fprintf(out, "  box [%.9g %.9g %.9g] .. [%.9g %.9g %.9g] (relative to the origin)\n", p->box_min[0],
         p->box_min[1], p->box_min[2], p->box_max[0], p->box_max[1], p->box_max[2]);
  fprintf(out, "  origin %.17g %.17g %.17g\n", p->origin[0], p->origin[1], p->origin[2]);
  if (!gf_pack_has_field(p))
    fprintf(out, "  no field: the geometry image alone (drawn, never looked up)\n");
  else
    fprintf(out, "  field hits: %.2f%% of entries\n", entries ? 100.0 * field_hits(p) / entries : 0.0);
  const gf_pack_section *ix = gf_pack_find(p, GF_PACK_FIELD_INDEX);
  if (ix)
    fprintf(out, "  sparse field: %llu of %llu tiles of 8x8 entries stored (%.1f%%)\n",
            (unsigned long long)field_section(p)->height,
            (unsigned long long)ix->width * ix->height,
            100.0 * field_section(p)->height / ((double)ix->width * ix->height));
  fprintf(out, "  %-11s %-8s %-6s %11s %13s %13s\n", "section", "encoding", "zip", "texels",
         "stored bytes", "raw bytes");
  for (uint32_t i = 0; i < p->section_count; i++) {
    const gf_pack_section *s = &p->sections[i];
    char texels[32];
    snprintf(texels, sizeof texels, "%ux%u", s->width, s->height);
    fprintf(out, "  %-11s %-8s %-6s %11s %13llu %13llu\n", gf_pack_kind_name(s->kind),
           gf_pack_encoding_name(s->encoding), compression_name(s->compression), texels,
           (unsigned long long)s->stored_size, (unsigned long long)s->raw_size);
  }
  fprintf(out, "  %llu bytes; checksums verified%s\n", (unsigned long long)p->file_size,
         S > TYPICAL_MAX_TEXTURE ? "; the field texture exceeds 16384 texels a side" : "");
}

/* --png: the field's coverage, the fraction of hits in each block of
 * entries (rows: the sample a segment starts from; columns: where it ends),
 * at most 1024 pixels a side, on the colormap with its legend 0 .. 1. */
static int write_coverage_png(const char *path, const gf_pack *p, const char *out) {
  gf_error err = {0};
  if (p->n == 0) {
    tool_error("%s: --png pictures the field's coverage, and this .gfp has no field", path);
    return TOOL_EXIT_FAILURE;
  }
  float *uv = NULL;
  if (gf_pack_decode_field(p, &uv, &err) != GF_OK)
    return tool_fail(&err);
  const uint64_t S = 6ull * p->n * p->n;
  uint32_t step = 1;
  while ((S + step - 1) / step > 1024)
    step++;
  const uint32_t w = (uint32_t)((S + step - 1) / step);
  float *cov = calloc((size_t)w * w, sizeof *cov);
  if (!cov) {
    gf_free(uv);
    tool_error("%s: out of memory for a %ux%u picture", path, w, w);
    return TOOL_EXIT_FAILURE;
  }
  for (uint64_t i = 0; i < S; i++)
    for (uint64_t j = 0; j < S; j++)
      cov[(i / step) * w + j / step] += uv[2 * (i * S + j)] >= 0;
  for (uint32_t y = 0; y < w; y++)
    for (uint32_t x = 0; x < w; x++) {
      uint64_t rows = (uint64_t)(y + 1) * step > S ? S - (uint64_t)y * step : step;
      uint64_t cols = (uint64_t)(x + 1) * step > S ? S - (uint64_t)x * step : step;
      cov[(size_t)y * w + x] /= (float)(rows * cols);
    }
  gf_free(uv);
  gf_status s =
      tool_png_write_scalar(out, w, w, cov, 1, w, 0, 1, "field coverage (hit fraction)", &err);
  free(cov);
  return s ? tool_fail(&err) : TOOL_EXIT_OK;
}

/* Parses "ox oy oz dx dy dz"; 0 on anything else. */
static int parse_ray(const char *line, double v[6]) {
  const char *s = line;
  for (int k = 0; k < 6; k++) {
    char *end;
    errno = 0;
    v[k] = strtod(s, &end);
    if (end == s || errno == ERANGE)
      return 0;
    s = end;
  }
  while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
    s++;
  return *s == 0;
}

static int trace_stdin(const char *path, const gf_pack *p, const inspect_options *o) {
  gf_lookup mode = GF_LOOKUP_REFINE;
  if (o->lookup && !gf_lookup_from_name(o->lookup, &mode))
    tool_usage_error("--lookup: unknown mode '%s' (nearest, linear or refine)", o->lookup);
  gf_error err = {0};
  gf_tracer *tr;
  if (gf_tracer_from_pack(p, &tr, &err) != GF_OK)
    return tool_fail(&err);
  if (!gf_tracer_has_field(tr)) { /* a .gfp without a field: refused, with the reason */
    gf_trace_ray none = {{0, 0, 0}, {0, 0, 1}, 0, 0};
    gf_trace_hit h;
    gf_tracer_lookup(tr, path, &none, mode, &h, &err);
    gf_tracer_free(tr);
    return tool_fail(&err);
  }
  char line[4096];
  long lineno = 0;
  int rc = TOOL_EXIT_OK;
  while (fgets(line, sizeof line, stdin)) {
    lineno++;
    double v[6];
    if (!strchr(line, '\n') && !feof(stdin)) {
      tool_error("standard input: line %ld: longer than %zu bytes", lineno, sizeof line - 1);
      rc = TOOL_EXIT_FAILURE;
      break;
    }
    if (!parse_ray(line, v)) {
      tool_error("standard input: line %ld: expected a ray 'ox oy oz dx dy dz'", lineno);
      rc = TOOL_EXIT_FAILURE;
      break;
    }
    gf_trace_ray ray = {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, 0, 0};
    gf_trace_hit h;
    int hit = gf_tracer_trace(tr, &ray, mode, &h);
    if (o->json) {
      tool_json j;
      json_begin(&j, stdout, 0);
      json_object_begin(&j);
      json_key(&j, "hit"), json_bool(&j, hit);
      if (hit) {
        json_key(&j, "t"), json_double(&j, h.t);
        json_key(&j, "position"), json_doubles(&j, h.position, 3);
        json_key(&j, "normal"), json_doubles(&j, h.normal, 3);
        json_key(&j, "uv"), json_doubles(&j, h.uv, 2);
        json_key(&j, "entry"), json_uint(&j, h.entry);
        json_key(&j, "exit"), json_uint(&j, h.exit);
        json_key(&j, "reverse"), json_bool(&j, h.reverse);
      }
      json_object_end(&j);
      json_end(&j);
    } else if (hit) {
      /* Round-trip precision: a hit far from zero keeps what binary64 holds. */
      printf("%.17g %.17g %.17g %.17g\n", h.t, h.position[0], h.position[1], h.position[2]);
    } else {
      printf("miss\n");
    }
  }
  if (ferror(stdin)) {
    tool_error("standard input: read error");
    rc = TOOL_EXIT_FAILURE;
  }
  if (fflush(stdout) != 0) {
    tool_error("%s: writing standard output failed", path);
    rc = TOOL_EXIT_FAILURE;
  }
  gf_tracer_free(tr);
  return rc;
}

int inspect_gfp(const char *path, const void *data, size_t size, const inspect_options *o) {
  gf_error err = {0};
  gf_pack *p = NULL;
  gf_status st = data ? gf_pack_read_memory(data, size, tool_input_name(path), NULL, &p, &err)
                      : gf_pack_read(path, NULL, &p, &err);
  if (st != GF_OK)
    return tool_fail(&err);
  int rc = TOOL_EXIT_OK;
  if (o->trace)
    rc = trace_stdin(path, p, o);
  else if (o->json)
    print_json(path, p);
  else if (!o->args->quiet)
    print_human(tool_input_name(path), p);
  if (rc == TOOL_EXIT_OK && o->png)
    rc = write_coverage_png(tool_input_name(path), p, o->png);
  gf_pack_free(p);
  return rc;
}
