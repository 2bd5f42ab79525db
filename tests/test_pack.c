/* .gfp files: exact lossless round trips, quantization within the
 * documented bounds, bytes independent of the thread count, and a reader
 * that survives every truncation and every byte flip of a valid file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/pack.h"
#include "gf/trace.h"
#include "test_support.h"
#include "test_trace_util.h"

static void put32(unsigned char *p, uint32_t v) {
  for (int k = 0; k < 4; k++)
    p[k] = (unsigned char)(v >> (8 * k));
}
static uint32_t get32(const unsigned char *p) {
  return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Rewrites the header checksum after a deliberate edit of the header. */
static void reseal(unsigned char *d) {
  uint32_t count = get32(d + 12);
  uint32_t crc = gf_crc32c(0, d, 156);
  crc = gf_crc32c(crc, d + GF_PACK_HEADER_SIZE, (size_t)count * GF_PACK_SECTION_ENTRY_SIZE);
  put32(d + 156, crc);
}

/* A small image with every section, and a field with a mix of hits and
 * misses (the sphere's brute-force field). */
static gf_gimage *colored_sphere(uint32_t N) {
  gf_gimage *src = tu_sphere_gimage(N), *g;
  gf_gimage_create(N, GF_MESH_NORMAL | GF_MESH_COLOR, &g, NULL);
  size_t count = (size_t)N * N * 3;
  memcpy(g->positions, src->positions, count * sizeof(float));
  memcpy(g->normals, src->normals, count * sizeof(float));
  for (size_t i = 0; i < count; i++)
    g->colors[i] = 0.5f + 0.5f * src->positions[i];
  gf_gimage_update_bounds(g);
  g->source_hash = 0x0123456789abcdefull;
  gf_gimage_free(src);
  return g;
}

static void test_crc(void) {
  /* The standard check value of CRC-32C. */
  CHECK_INT(gf_crc32c(0, "123456789", 9), 0xE3069283u);
  unsigned char buf[100];
  for (int i = 0; i < 100; i++)
    buf[i] = (unsigned char)(i * 7);
  CHECK_INT(gf_crc32c(gf_crc32c(0, buf, 37), buf + 37, 63), gf_crc32c(0, buf, 100));
}

static void test_lossless(const gf_gimage *g, const gf_field *f) {
  gf_error err = {0};
  gf_pack_options opt = {0};
  opt.lossless = 1;
  opt.dense = 1; /* the 1.1 field uv section (the sparse layout: test_sparse.c) */
  void *data = NULL;
  size_t size = 0;
  gf_pack_report rep;
  CHECK_OK(gf_pack_build(g, f, &opt, &data, &size, &rep, &err), &err);
  CHECK_INT(rep.bytes, size);
  CHECK_INT(rep.section_count, 4);
  gf_pack *p = NULL;
  CHECK_OK(gf_pack_read_memory(data, size, "lossless.gfp", NULL, &p, &err), &err);
  if (!p)
    return;
  CHECK_INT(p->n, f->n);
  CHECK_INT(p->gimage_size, g->size);
  CHECK_INT(p->source_hash, g->source_hash);
  CHECK(p->box_min[0] == f->box_min[0] && p->box_max[2] == f->box_max[2]);
  CHECK_INT(gf_pack_find(p, GF_PACK_FIELD_UV)->encoding, GF_PACK_FLOAT32);
  gf_gimage *d = NULL;
  float *uv = NULL;
  CHECK_OK(gf_pack_decode_gimage(p, &d, &err), &err);
  CHECK_OK(gf_pack_decode_field(p, &uv, &err), &err);
  size_t count = (size_t)g->size * g->size * 3;
  size_t entries = (size_t)f->samples * f->samples * 2;
  CHECK(d && memcmp(d->positions, g->positions, count * sizeof(float)) == 0);
  CHECK(d && memcmp(d->normals, g->normals, count * sizeof(float)) == 0);
  CHECK(d && memcmp(d->colors, g->colors, count * sizeof(float)) == 0);
  CHECK(uv && memcmp(uv, f->uv, entries * sizeof(float)) == 0);
  gf_gimage_free(d);
  gf_free(uv);
  gf_pack_free(p);
  gf_free(data);
}

static void test_quantized(const gf_gimage *g, const gf_field *f) {
  gf_error err = {0};
  void *data = NULL;
  size_t size = 0;
  gf_pack_report rep;
  gf_pack_options dense = {0};
  dense.dense = 1;
  CHECK_OK(gf_pack_build(g, f, &dense, &data, &size, &rep, &err), &err);
  gf_pack *p = NULL;
  CHECK_OK(gf_pack_read_memory(data, size, "q.gfp", NULL, &p, &err), &err);
  if (!p)
    return;
  CHECK_INT(gf_pack_find(p, GF_PACK_FIELD_UV)->encoding, GF_PACK_UV16);
  CHECK_INT(gf_pack_find(p, GF_PACK_POSITIONS)->encoding, GF_PACK_UNORM16);
  CHECK_INT(gf_pack_find(p, GF_PACK_NORMALS)->encoding, GF_PACK_OCT16);
  CHECK_INT(gf_pack_find(p, GF_PACK_COLORS)->encoding, GF_PACK_UNORM16);
  gf_gimage *d = NULL;
  float *uv = NULL;
  CHECK_OK(gf_pack_decode_gimage(p, &d, &err), &err);
  CHECK_OK(gf_pack_decode_field(p, &uv, &err), &err);
  if (!d || !uv)
    return;
  /* The documented bounds (formats/gfp.md, "Encodings"). */
  double uv_bound = 0.5 / 65534 + 1.2e-7, worst_uv = 0;
  size_t entries = (size_t)f->samples * f->samples, miss_mismatch = 0;
  for (size_t e = 0; e < entries; e++) {
    int was_miss = f->uv[2 * e] < 0, is_miss = uv[2 * e] < 0;
    if (was_miss != is_miss)
      miss_mismatch++;
    if (was_miss || is_miss)
      continue;
    for (int k = 0; k < 2; k++) {
      double x = fabs((double)uv[2 * e + k] - f->uv[2 * e + k]);
      if (x > worst_uv)
        worst_uv = x;
    }
  }
  CHECK_INT(miss_mismatch, 0);
  CHECK(worst_uv <= uv_bound);
  CHECK(worst_uv > 0); /* it is quantized */
  CHECK(rep.uv_error == worst_uv);
  CHECK(rep.uv_position_error <= rep.uv_position_bound);
  CHECK(rep.uv_position_bound < 1e-3);
  double worst_axis = 0, worst_deg = 0, worst_color = 0;
  for (size_t i = 0; i < (size_t)g->size * g->size; i++) {
    for (int k = 0; k < 3; k++) {
      double ext = (double)f->box_max[k] - f->box_min[k];
      double x = fabs((double)d->positions[3 * i + k] - g->positions[3 * i + k]) / ext;
      if (x > worst_axis)
        worst_axis = x;
      double c = fabs((double)d->colors[3 * i + k] - g->colors[3 * i + k]);
      if (c > worst_color)
        worst_color = c;
    }
    const float *a = g->normals + 3 * i, *b = d->normals + 3 * i;
    double dot = (double)a[0] * b[0] + (double)a[1] * b[1] + (double)a[2] * b[2];
    double cx = (double)a[1] * b[2] - (double)a[2] * b[1];
    double cy = (double)a[2] * b[0] - (double)a[0] * b[2];
    double cz = (double)a[0] * b[1] - (double)a[1] * b[0];
    double deg = atan2(sqrt(cx * cx + cy * cy + cz * cz), dot) * 180 / 3.14159265358979323846;
    if (deg > worst_deg)
      worst_deg = deg;
  }
  CHECK(worst_axis <= 0.5 / 65535 + 1e-7);
  CHECK(worst_deg <= 0.01);
  CHECK(fabs(worst_deg - rep.normal_error_deg) < 1e-9);
  CHECK(worst_color <= 0.5 / 65535 + 1e-7);
  CHECK(rep.position_error <= rep.position_bound);
  CHECK(rep.normal_error_deg <= 0.01);
  CHECK(rep.color_error <= 0.5 / 65535 + 1e-7);
  /* Quantized is smaller. */
  void *lossless;
  size_t lsize;
  gf_pack_options opt = {0};
  opt.lossless = 1;
  opt.dense = 1;
  CHECK_OK(gf_pack_build(g, f, &opt, &lossless, &lsize, NULL, &err), &err);
  CHECK(size < lsize);
  gf_free(lossless);
  gf_gimage_free(d);
  gf_free(uv);
  gf_pack_free(p);
  gf_free(data);
}

static void test_omit_and_store(const gf_gimage *g, const gf_field *f) {
  gf_error err = {0};
  gf_pack_options opt = {0};
  opt.omit = GF_MESH_NORMAL | GF_MESH_COLOR;
  opt.level = -1; /* stored */
  opt.dense = 1;
  void *data;
  size_t size;
  CHECK_OK(gf_pack_build(g, f, &opt, &data, &size, NULL, &err), &err);
  gf_pack *p = NULL;
  CHECK_OK(gf_pack_read_memory(data, size, "omit.gfp", NULL, &p, &err), &err);
  if (p) {
    CHECK_INT(p->section_count, 2);
    CHECK(gf_pack_find(p, GF_PACK_NORMALS) == NULL);
    CHECK(gf_pack_find(p, GF_PACK_COLORS) == NULL);
    CHECK_INT(gf_pack_find(p, GF_PACK_FIELD_UV)->compression, GF_PACK_STORED);
    /* Sections are texture-ready: the field's raw bytes at its offset. */
    const gf_pack_section *s = gf_pack_find(p, GF_PACK_FIELD_UV);
    CHECK(memcmp((const unsigned char *)data + s->offset, s->data, s->raw_size) == 0);
    CHECK_INT(s->offset % 64, 0);
    gf_gimage *d = NULL;
    CHECK_OK(gf_pack_decode_gimage(p, &d, &err), &err);
    CHECK(d && !d->normals && !d->colors);
    gf_gimage_free(d);
  }
  gf_pack_free(p);
  gf_free(data);
}

/* Bytes do not depend on the number of compression threads (zstd's
 * multithreaded frames depend on the job size only). The field is big
 * enough for several zstd jobs. */
static void test_threads(void) {
  gf_error err = {0};
  gf_gimage *g = tu_sphere_gimage(9);
  gf_field *f = tu_field_alloc(g, 12);
  uint64_t rng = 7;
  size_t entries = (size_t)f->samples * f->samples;
  for (size_t e = 0; e < entries; e++) {
    if (tu_rand(&rng) < 0.3)
      continue;
    /* Compressible but not trivially so. */
    f->uv[2 * e] = (float)((e % 977) / 977.0);
    f->uv[2 * e + 1] = (float)floor(tu_rand(&rng) * 64) / 64;
  }
  void *ref = NULL;
  size_t ref_size = 0;
  for (int lossless = 0; lossless <= 1; lossless++)
    for (int threads = 1; threads <= 4; threads++) {
      gf_pack_options opt = {0};
      opt.threads = threads;
      opt.lossless = lossless;
      void *data;
      size_t size;
      CHECK_OK(gf_pack_build(g, f, &opt, &data, &size, NULL, &err), &err);
      if (threads == 1) {
        gf_free(ref);
        ref = data;
        ref_size = size;
        continue;
      }
      CHECK(size == ref_size && memcmp(data, ref, size) == 0);
      gf_free(data);
    }
  gf_free(ref);
  tu_field_free(f);
  gf_gimage_free(g);
}

static void test_corruption(const gf_gimage *g, const gf_field *f) {
  gf_error err = {0};
  for (int lossless = 0; lossless <= 1; lossless++) {
    gf_pack_options opt = {0};
    opt.lossless = lossless;
    unsigned char *data;
    size_t size;
    CHECK_OK(gf_pack_build(g, f, &opt, (void **)&data, &size, NULL, &err), &err);
    gf_pack *p = NULL;
    /* Every truncation: a clear format error. */
    size_t bad_trunc = 0;
    for (size_t len = 0; len < size; len++) {
      unsigned char *copy = malloc(len ? len : 1);
      memcpy(copy, data, len);
      gf_status st = gf_pack_read_memory(copy, len, "t.gfp", NULL, &p, &err);
      if (st != GF_ERR_FORMAT || p || !strstr(err.message, "t.gfp"))
        bad_trunc++;
      gf_pack_free(p);
      p = NULL;
      free(copy);
    }
    CHECK_INT(bad_trunc, 0);
    /* Every byte flipped: an error, never a crash (each byte is covered by a
     * checksum or must be zero). */
    size_t accepted = 0;
    for (size_t i = 0; i < size; i++) {
      data[i] ^= 0x5A;
      gf_status st = gf_pack_read_memory(data, size, "f.gfp", NULL, &p, &err);
      if (st == GF_OK)
        accepted++;
      gf_pack_free(p);
      p = NULL;
      data[i] ^= 0x5A;
    }
    CHECK_INT(accepted, 0);
    CHECK_OK(gf_pack_read_memory(data, size, "ok.gfp", NULL, &p, &err), &err);
    gf_pack_free(p);
    p = NULL;

    /* Version, magic, limits, each with a valid checksum. */
    unsigned char *c = malloc(size);
    memcpy(c, data, size);
    put32(c + 4, 2); /* major 2 */
    reseal(c);
    CHECK_STATUS(gf_pack_read_memory(c, size, "v.gfp", NULL, &p, &err), GF_ERR_UNSUPPORTED);
    CHECK(strstr(err.message, "version 2.0") != NULL);
    memcpy(c, data, size);
    c[6] = 7; /* minor 7: accepted */
    reseal(c);
    CHECK_OK(gf_pack_read_memory(c, size, "m.gfp", NULL, &p, &err), &err);
    gf_pack_free(p);
    p = NULL;
    memcpy(c, data, size);
    c[0] = 'X';
    CHECK_STATUS(gf_pack_read_memory(c, size, "x.gfp", NULL, &p, &err), GF_ERR_FORMAT);
    CHECK(strstr(err.message, "magic") != NULL);
    memcpy(c, data, size);
    put32(c + 24, 64); /* n = 64: the sections no longer fit it */
    reseal(c);
    CHECK_STATUS(gf_pack_read_memory(c, size, "n.gfp", NULL, &p, &err), GF_ERR_FORMAT);
    memcpy(c, data, size);
    put32(c + 24, 100000); /* n out of range */
    reseal(c);
    CHECK_STATUS(gf_pack_read_memory(c, size, "n.gfp", NULL, &p, &err), GF_ERR_FORMAT);
    CHECK(strstr(err.message, "out of range") != NULL);
    memcpy(c, data, size);
    /* A field section that claims a huge raw size from few stored bytes. */
    unsigned char *e = c + GF_PACK_HEADER_SIZE;
    put32(c + 24, 64);
    put32(e + 12, 6 * 64 * 64);
    put32(e + 16, 6 * 64 * 64);
    uint64_t raw = (uint64_t)6 * 64 * 64 * 6 * 64 * 64 * (lossless ? 8 : 4);
    put32(e + 48, (uint32_t)raw);
    put32(e + 52, (uint32_t)(raw >> 32));
    reseal(c);
    gf_status st = gf_pack_read_memory(c, size, "big.gfp", NULL, &p, &err);
    CHECK(st == GF_ERR_FORMAT || st == GF_ERR_LIMIT);
    CHECK(p == NULL);
    /* The byte budget. */
    gf_pack_read_options ro = {0};
    ro.max_bytes = 1000;
    CHECK_STATUS(gf_pack_read_memory(data, size, "b.gfp", &ro, &p, &err), GF_ERR_LIMIT);
    ro.max_bytes = 0;
    ro.header_only = 1;
    CHECK_OK(gf_pack_read_memory(data, size, "h.gfp", &ro, &p, &err), &err);
    CHECK(p && p->sections[0].data == NULL);
    gf_pack_free(p);
    p = NULL;
    free(c);
    gf_free(data);
  }
}

static void test_bad_inputs(const gf_gimage *g, gf_field *f) {
  gf_error err = {0};
  void *data;
  size_t size;
  float keep = f->uv[100];
  f->uv[100] = 1.5f;
  CHECK_STATUS(gf_pack_build(g, f, NULL, &data, &size, NULL, &err), GF_ERR_INVALID);
  f->uv[100] = NAN;
  CHECK_STATUS(gf_pack_build(g, f, NULL, &data, &size, NULL, &err), GF_ERR_INVALID);
  f->uv[100] = keep;
  f->row_end--;
  CHECK_STATUS(gf_pack_build(g, f, NULL, &data, &size, NULL, &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "whole field") != NULL);
  f->row_end++;
  float b = f->box_max[0];
  f->box_max[0] = 0;
  CHECK_STATUS(gf_pack_build(g, f, NULL, &data, &size, NULL, &err), GF_ERR_INVALID);
  f->box_max[0] = b;
  f->gimage_hash = 12345;
  CHECK_STATUS(gf_pack_build(g, f, NULL, &data, &size, NULL, &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "another geometry image") != NULL);
  f->gimage_hash = 0;
  g->positions[5] = INFINITY;
  CHECK_STATUS(gf_pack_build(g, f, NULL, &data, &size, NULL, &err), GF_ERR_INVALID);
  g->positions[5] = 0;
}

/* A local frame (gf/pack.h): the origin travels in its own section, bitwise,
 * and the tracer takes and gives object coordinates. */
static void test_origin(gf_gimage *g, gf_field *f) {
  gf_error err = {0};
  const double far[3] = {1e7 + 0.1, -2.5e-3, 1.0 / 3};
  gf_tracer *near_tr = NULL;
  CHECK_OK(gf_tracer_create(g, f, &near_tr, &err), &err);
  memcpy(g->origin, far, sizeof far);
  /* The image and the field must agree on the frame. */
  void *data = NULL;
  size_t size = 0;
  CHECK_STATUS(gf_pack_build(g, f, NULL, &data, &size, NULL, &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "different frames") != NULL);
  gf_tracer *tr = NULL;
  CHECK_STATUS(gf_tracer_create(g, f, &tr, &err), GF_ERR_INVALID);
  memcpy(f->origin, far, sizeof far);
  gf_pack_options opt = {0};
  opt.lossless = 1;
  gf_pack_report rep;
  CHECK_OK(gf_pack_build(g, f, &opt, &data, &size, &rep, &err), &err);
  /* positions, normals, colors, origin, then the sparse field's index and
   * tiles (by kind) */
  CHECK_INT(rep.section_count, 6);
  CHECK_INT(rep.sections[3].kind, GF_PACK_ORIGIN);
  gf_pack *p = NULL;
  CHECK_OK(gf_pack_read_memory(data, size, "far.gfp", NULL, &p, &err), &err);
  if (p) {
    CHECK_INT(p->version_minor, GF_PACK_VERSION_MINOR);
    CHECK(memcmp(p->origin, far, sizeof far) == 0);
    const gf_pack_section *os = gf_pack_find(p, GF_PACK_ORIGIN);
    CHECK(os && os->encoding == GF_PACK_FLOAT64 && os->width == 1 && os->components == 3 &&
          os->component_bytes == 8 && os->compression == GF_PACK_STORED);
    CHECK(strcmp(gf_pack_kind_name(GF_PACK_ORIGIN), "origin") == 0);
    gf_gimage *d = NULL;
    CHECK_OK(gf_pack_decode_gimage(p, &d, &err), &err);
    if (d)
      CHECK(memcmp(d->origin, far, sizeof far) == 0 &&
            memcmp(d->positions, g->positions, 3 * sizeof(float) * g->size * g->size) == 0);
    gf_gimage_free(d);
    /* Rays in object coordinates: the hits of the object at the origin,
     * moved by it. */
    CHECK_OK(gf_tracer_from_pack(p, &tr, &err), &err);
    if (tr && near_tr) {
      gf_tracer_info info;
      gf_tracer_get_info(tr, &info);
      CHECK(memcmp(info.origin, far, sizeof far) == 0);
      int rays = 0, same = 0;
      for (int i = 0; i < 64; i++) {
        gf_trace_ray a = {{0.3 * sin(i), 2.5, 0.4 * cos(3.0 * i)}, {0.1 * cos(i), -1, 0.05}, 0, 0};
        gf_trace_ray b = a;
        for (int k = 0; k < 3; k++)
          b.origin[k] += far[k];
        gf_trace_hit ha, hb;
        gf_tracer_trace(near_tr, &a, GF_LOOKUP_REFINE, &ha);
        gf_tracer_trace(tr, &b, GF_LOOKUP_REFINE, &hb);
        rays += ha.hit;
        if (ha.hit == hb.hit &&
            (!ha.hit ||
             (fabs(ha.t - hb.t) < 1e-8 && fabs(hb.position[0] - far[0] - ha.position[0]) < 1e-8 &&
              fabs(hb.position[1] - far[1] - ha.position[1]) < 1e-8 &&
              fabs(hb.position[2] - far[2] - ha.position[2]) < 1e-8)))
          same++;
      }
      CHECK(rays > 16);
      CHECK_INT(same, 64);
      double sp[3], sq[3];
      CHECK(gf_tracer_sample_position(tr, 7, sp) && gf_tracer_sample_position(near_tr, 7, sq));
      CHECK(fabs(sp[0] - far[0] - sq[0]) < 1e-8 && fabs(sp[2] - far[2] - sq[2]) < 1e-8);
    }
    gf_tracer_free(tr);
  }
  gf_pack_free(p);
  /* header_only still gives the origin. */
  gf_pack_read_options ho = {0};
  ho.header_only = 1;
  CHECK_OK(gf_pack_read_memory(data, size, "far.gfp", &ho, &p, &err), &err);
  if (p)
    CHECK(memcmp(p->origin, far, sizeof far) == 0);
  gf_pack_free(p);
  p = NULL;
  /* A non-finite origin, checksums made right, is refused. */
  unsigned char *d = data;
  for (uint32_t i = 0; i < get32(d + 12); i++) {
    unsigned char *e = d + GF_PACK_HEADER_SIZE + (size_t)i * GF_PACK_SECTION_ENTRY_SIZE;
    if (get32(e) != GF_PACK_ORIGIN)
      continue;
    unsigned char *v = d + (get32(e + 32) | (size_t)get32(e + 36) << 32);
    double nan = NAN;
    memcpy(v + 8, &nan, 8); /* the test runs little-endian hosts, like the format */
    uint32_t c = gf_crc32c(0, v, 24);
    put32(e + 56, c);
    put32(e + 60, c);
    reseal(d);
  }
  CHECK_STATUS(gf_pack_read_memory(data, size, "nan.gfp", NULL, &p, &err), GF_ERR_FORMAT);
  CHECK(strstr(err.message, "origin") != NULL && strstr(err.message, "not finite") != NULL);
  gf_free(data);
  /* Every truncation and byte flip of a file with an origin section. */
  test_corruption(g, f);
  gf_tracer_free(near_tr);
  memset(g->origin, 0, sizeof g->origin);
  memset(f->origin, 0, sizeof f->origin);
}

int main(void) {
  test_crc();
  gf_gimage *g = colored_sphere(9);
  gf_field *f = tu_field_alloc(g, 2);
  tu_field_brute(f, g);
  size_t hits = 0;
  for (size_t e = 0; e < (size_t)f->samples * f->samples; e++)
    hits += f->uv[2 * e] >= 0;
  CHECK(hits > 100);
  test_lossless(g, f);
  test_quantized(g, f);
  test_omit_and_store(g, f);
  test_threads();
  test_corruption(g, f);
  test_origin(g, f);
  float keep = g->positions[5];
  test_bad_inputs(g, f);
  g->positions[5] = keep;
  tu_field_free(f);
  gf_gimage_free(g);
  return gf_test_finish("test_pack");
}
