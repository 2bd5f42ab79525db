/* The sparse field (formats/gfp.md 1.2, "Sparse field") and the .gfp
 * without a field ("No field"):
 *  - sparse and dense tables of the same field give bitwise the same hits
 *    (gf_trace_hit compared with memcmp) on well over 100K rays, in every
 *    lookup mode, for uv16 and float32 entries, at an n whose table is a
 *    multiple of the tile (n = 4: S = 96) and one that is not (n = 5:
 *    S = 150, the last tiles reach past the table);
 *  - the layout is the spec's: the index read in row order names 1..K, the
 *    tiles hold the dense entries where the spec puts them (checked here
 *    from the formula, not through libgf's decoder), every same-face tile is
 *    stored as nothing;
 *  - a corrupt index or tile (resealed under valid checksums) is refused by
 *    the reader with a message naming it, never read as a wrong hit;
 *  - a pack without a field reads, makes a tracer whose lookups are
 *    refused, and keeps its image. */
#include <stdlib.h>
#include <string.h>

#include "gf/field.h"
#include "gf/io.h"
#include "gf/pack.h"
#include "gf/trace.h"
#include "test_support.h"
#include "test_trace_util.h"

static uint32_t le32(const unsigned char *p) {
  return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static uint64_t le64(const unsigned char *p) {
  return le32(p) | (uint64_t)le32(p + 4) << 32;
}
static void put32(unsigned char *p, uint32_t v) {
  for (int k = 0; k < 4; k++)
    p[k] = (unsigned char)(v >> (8 * k));
}

static void *build(const gf_gimage *g, const gf_field *f, int dense, int lossless, int level,
                   size_t *size, gf_pack_report *rep) {
  gf_pack_options o = {0};
  o.dense = dense;
  o.lossless = lossless;
  o.level = level;
  gf_error err = {0};
  void *data = NULL;
  CHECK_OK(gf_pack_build(g, f, &o, &data, size, rep, &err), &err);
  return data;
}

static gf_pack *read_pack(const void *data, size_t size) {
  gf_error err = {0};
  gf_pack *p = NULL;
  CHECK_OK(gf_pack_read_memory(data, size, "t.gfp", NULL, &p, &err), &err);
  return p;
}

/* A ray: from outside through two random box-surface points, or from a
 * random point inside the box (a reflection's origin) in a random direction. */
static void random_ray(const gf_field *f, uint64_t *rng, gf_trace_ray *r) {
  double a[3], b[3];
  memset(r, 0, sizeof *r);
  int inside = tu_rand(rng) < 0.3;
  for (int pass = 0; pass < 2; pass++) {
    double *p = pass ? b : a;
    int face = (int)(tu_rand(rng) * 6), k = face / 2;
    for (int m = 0; m < 3; m++)
      p[m] = f->box_min[m] + tu_rand(rng) * ((double)f->box_max[m] - f->box_min[m]);
    if (!(inside && pass == 0))
      p[k] = face & 1 ? f->box_max[k] : f->box_min[k];
  }
  for (int m = 0; m < 3; m++) {
    r->direction[m] = b[m] - a[m];
    r->origin[m] = inside ? a[m] : a[m] - 0.5 * r->direction[m];
  }
  r->tmin = inside ? 1e-4 : 0;
}

/* Bitwise equal hits of two tracers on `count` rays per mode; returns hits. */
static long same_hits(const gf_tracer *a, const gf_tracer *b, const gf_field *f, int count,
                      uint64_t seed) {
  long hits = 0, differ = 0;
  for (int mode = 0; mode < 3; mode++) {
    uint64_t rng = seed + (uint64_t)mode;
    for (int i = 0; i < count; i++) {
      gf_trace_ray r;
      random_ray(f, &rng, &r);
      gf_trace_hit ha, hb;
      int xa = gf_tracer_trace(a, &r, (gf_lookup)mode, &ha);
      int xb = gf_tracer_trace(b, &r, (gf_lookup)mode, &hb);
      hits += xa;
      if (xa != xb || memcmp(&ha, &hb, sizeof ha) != 0)
        differ++;
    }
  }
  CHECK_INT(differ, 0);
  return hits;
}

/* The section table entry of a kind: its byte offset in the file, or 0. */
static size_t entry_of(const unsigned char *d, uint32_t kind) {
  uint32_t count = le32(d + 12);
  for (uint32_t i = 0; i < count; i++) {
    size_t e = GF_PACK_HEADER_SIZE + (size_t)i * GF_PACK_SECTION_ENTRY_SIZE;
    if (le32(d + e) == kind)
      return e;
  }
  return 0;
}

/* The spec's layout, read from the bytes of an uncompressed sparse file:
 * each dense entry is where formats/gfp.md puts it in the tiles. */
static void check_layout(const unsigned char *sparse, const gf_pack *dense, uint32_t n) {
  size_t ei = entry_of(sparse, GF_PACK_FIELD_INDEX), et = entry_of(sparse, GF_PACK_FIELD_TILES);
  CHECK(ei && et && !entry_of(sparse, GF_PACK_FIELD_UV));
  if (!ei || !et)
    return;
  CHECK_INT(le32(sparse + ei + 8), GF_PACK_STORED);
  CHECK_INT(le32(sparse + et + 8), GF_PACK_STORED);
  const unsigned char *index = sparse + le64(sparse + ei + 32);
  const unsigned char *tiles = sparse + le64(sparse + et + 32);
  uint32_t S = 6 * n * n, M = (S + 7) / 8, K = le32(sparse + et + 16);
  CHECK_INT(le32(sparse + ei + 12), M);
  CHECK_INT(le32(sparse + et + 12), 64);
  const unsigned char *full = gf_pack_find(dense, GF_PACK_FIELD_UV)->data;
  uint32_t next = 1;
  long wrong = 0, same_face_stored = 0;
  for (uint32_t a = 0; a < M; a++)
    for (uint32_t b = 0; b < M; b++) {
      uint32_t k = le32(index + 4 * ((size_t)a * M + b));
      if (k) {
        wrong += k != next++;
        /* A tile wholly inside one face's block of rows and columns. */
        uint32_t fa0 = 8 * a / (n * n), fa1 = (8 * a + 7) / (n * n);
        uint32_t fb0 = 8 * b / (n * n), fb1 = (8 * b + 7) / (n * n);
        same_face_stored += fa0 == fa1 && fb0 == fb1 && fa0 == fb0 && 8 * a + 7 < S;
      }
      for (uint32_t r = 0; r < 8; r++)
        for (uint32_t c = 0; c < 8; c++) {
          uint32_t i = 8 * a + r, j = 8 * b + c;
          uint32_t want_u = 65535, want_v = 65535;
          if (i < S && j < S) {
            want_u = full[4 * ((size_t)i * S + j)] | full[4 * ((size_t)i * S + j) + 1] << 8;
            want_v = full[4 * ((size_t)i * S + j) + 2] | full[4 * ((size_t)i * S + j) + 3] << 8;
          }
          uint32_t got_u = 65535, got_v = 65535;
          if (k) {
            const unsigned char *t = tiles + 4 * ((size_t)(k - 1) * 64 + 8 * r + c);
            got_u = t[0] | t[1] << 8;
            got_v = t[2] | t[3] << 8;
          }
          wrong += got_u != want_u || got_v != want_v;
        }
    }
  CHECK_INT(next - 1, K);
  CHECK_INT(wrong, 0);
  CHECK_INT(same_face_stored, 0);
}

static void test_sparse_equals_dense(uint32_t n, int rays) {
  gf_gimage *g = tu_torus_gimage(33, 1.0, 0.35);
  gf_field *f = NULL;
  gf_tracer *direct = NULL;
  gf_error err = {0};
  CHECK_OK(tu_tracer_build(g, n, &f, &direct, &err), &err);
  if (!f) {
    gf_gimage_free(g);
    return;
  }
  for (int lossless = 0; lossless < 2; lossless++) {
    size_t ds, ss;
    gf_pack_report dr, sr;
    void *dd = build(g, f, 1, lossless, -1, &ds, &dr);
    void *sd = build(g, f, 0, lossless, -1, &ss, &sr);
    gf_pack *dp = dd ? read_pack(dd, ds) : NULL, *sp = sd ? read_pack(sd, ss) : NULL;
    if (dp && sp) {
      CHECK(gf_pack_has_field(sp) && gf_pack_field_is_sparse(sp));
      CHECK(gf_pack_has_field(dp) && !gf_pack_field_is_sparse(dp));
      uint32_t S = 6 * n * n, M = (S + 7) / 8;
      CHECK_INT(sr.tiles, (size_t)M * M);
      /* The torus misses a third of the chords or more: some tiles go. */
      CHECK(sr.tiles_stored > 0 && sr.tiles_stored < sr.tiles);
      CHECK(ss < ds);
      if (!lossless)
        check_layout(sd, dp, n);
      float *du = NULL, *su = NULL;
      CHECK_OK(gf_pack_decode_field(dp, &du, &err), &err);
      CHECK_OK(gf_pack_decode_field(sp, &su, &err), &err);
      if (du && su)
        CHECK(memcmp(du, su, (size_t)S * S * 2 * sizeof(float)) == 0);
      gf_free(du);
      gf_free(su);
      gf_tracer *dt = NULL, *st = NULL;
      CHECK_OK(gf_tracer_from_pack(dp, &dt, &err), &err);
      CHECK_OK(gf_tracer_from_pack(sp, &st, &err), &err);
      if (dt && st) {
        gf_tracer_info di, si;
        gf_tracer_get_info(dt, &di);
        gf_tracer_get_info(st, &si);
        CHECK(!di.sparse_field && si.sparse_field && si.has_field);
        CHECK(si.field_bytes < di.field_bytes);
        long hits = same_hits(dt, st, f, rays, 100 + n + 10 * (uint64_t)lossless);
        /* Some rays of each mode hit (the comparison is not of misses alone). */
        CHECK(hits > rays / 4);
      }
      gf_tracer_free(dt);
      gf_tracer_free(st);
    }
    gf_pack_free(dp);
    gf_pack_free(sp);
    gf_free(dd);
    gf_free(sd);
  }
  gf_tracer_free(direct);
  gf_field_free(f);
  gf_gimage_free(g);
}

/* Recomputes the checksums of the section at table entry e (stored, so
 * stored == raw) and of the header. */
static void reseal(unsigned char *d, size_t e) {
  size_t off = (size_t)le64(d + e + 32), sz = (size_t)le64(d + e + 40);
  uint32_t c = gf_crc32c(0, d + off, sz);
  put32(d + e + 56, c);
  put32(d + e + 60, c);
  uint32_t count = le32(d + 12);
  uint32_t h = gf_crc32c(0, d, 156);
  h = gf_crc32c(h, d + GF_PACK_HEADER_SIZE, (size_t)count * GF_PACK_SECTION_ENTRY_SIZE);
  put32(d + 156, h);
}

static void expect_refused(const unsigned char *d, size_t size, const char *fragment) {
  gf_error err = {0};
  gf_pack *p = NULL;
  CHECK_STATUS(gf_pack_read_memory(d, size, "bad.gfp", NULL, &p, &err), GF_ERR_FORMAT);
  CHECK(p == NULL);
  if (!strstr(err.message, fragment))
    gf_test_fail(__FILE__, __LINE__, "message \"%s\" lacks \"%s\"", err.message, fragment);
  gf_pack_free(p);
}

static void test_corrupt_index(void) {
  gf_gimage *g = tu_torus_gimage(17, 1.0, 0.35);
  gf_field *f = NULL;
  gf_tracer *tr = NULL;
  gf_error err = {0};
  CHECK_OK(tu_tracer_build(g, 5, &f, &tr, &err), &err); /* S = 150: edge tiles */
  size_t size;
  gf_pack_report rep;
  unsigned char *good = f ? build(g, f, 0, 0, -1, &size, &rep) : NULL;
  if (!good) {
    gf_tracer_free(tr);
    gf_field_free(f);
    gf_gimage_free(g);
    return;
  }
  unsigned char *d = malloc(size);
  size_t ei = entry_of(good, GF_PACK_FIELD_INDEX), et = entry_of(good, GF_PACK_FIELD_TILES);
  size_t io = (size_t)le64(good + ei + 32), to = (size_t)le64(good + et + 32);
  uint32_t M = le32(good + ei + 12), K = le32(good + et + 16);
  /* The first stored and the first empty tile. */
  size_t first = SIZE_MAX, empty = SIZE_MAX, last = SIZE_MAX;
  for (size_t t = 0; t < (size_t)M * M; t++) {
    uint32_t k = le32(good + io + 4 * t);
    if (k && first == SIZE_MAX)
      first = t;
    if (k)
      last = t;
    if (!k && empty == SIZE_MAX)
      empty = t;
  }
  CHECK(first != SIZE_MAX && empty != SIZE_MAX && K >= 2);
  struct {
    size_t at;
    uint32_t value;
    const char *fragment;
  } cases[] = {
      {first, K + 1, "field_index"}, /* a tile past the tiles section */
      {first, 0, "field_index"},     /* a stored tile dropped: K - 1 named */
      {empty, 1, "field_index"},     /* a repeat of tile 1 */
      {first, 2, "field_index"},     /* out of order */
      {last, K + 7, "field_index"},  /* the last one past the end */
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    memcpy(d, good, size);
    put32(d + io + 4 * cases[c].at, cases[c].value);
    reseal(d, ei);
    expect_refused(d, size, cases[c].fragment);
  }
  /* A stored tile of misses only. */
  memcpy(d, good, size);
  memset(d + to, 0xFF, 64 * 4);
  reseal(d, et);
  expect_refused(d, size, "holds no hit");
  /* A hit past the table's edge: the tile of the last column (S = 150 =
   * 18 * 8 + 6: columns 6 and 7 of tile column 18 lie past it). */
  size_t edge = SIZE_MAX;
  for (size_t t = 0; t < (size_t)M * M && edge == SIZE_MAX; t++)
    if (t % M == M - 1 && le32(good + io + 4 * t))
      edge = t;
  CHECK(edge != SIZE_MAX);
  if (edge != SIZE_MAX) {
    memcpy(d, good, size);
    uint32_t k = le32(good + io + 4 * edge);
    unsigned char *texel = d + to + 4 * ((size_t)(k - 1) * 64 + 7);
    texel[0] = texel[1] = texel[2] = texel[3] = 0; /* uv (0, 0) at column 8 * 18 + 7 */
    reseal(d, et);
    expect_refused(d, size, "past the");
  }
  /* The tiles section's height disagreeing with the index. */
  memcpy(d, good, size);
  put32(d + et + 16, K - 1);
  reseal(d, et);
  expect_refused(d, size, "field_tiles");
  free(d);
  gf_free(good);
  gf_tracer_free(tr);
  gf_field_free(f);
  gf_gimage_free(g);
}

static void test_no_field(void) {
  gf_gimage *g = tu_sphere_gimage(17);
  size_t size;
  gf_pack_report rep;
  gf_error err = {0};
  unsigned char *d = build(g, NULL, 0, 0, 0, &size, &rep);
  gf_pack *p = d ? read_pack(d, size) : NULL;
  if (p) {
    CHECK_INT(p->n, 0);
    CHECK_INT(le32(d + 24), 0);
    CHECK_INT(le32(d + 6) & 0xFFFF, 2); /* minor version 2 */
    CHECK(!gf_pack_has_field(p) && !gf_pack_field_is_sparse(p));
    CHECK(!gf_pack_find(p, GF_PACK_FIELD_UV) && !gf_pack_find(p, GF_PACK_FIELD_INDEX));
    CHECK_INT(rep.field_hits, 0);
    float lo[3], hi[3];
    CHECK_OK(gf_field_box(g, lo, hi, &err), &err);
    for (int k = 0; k < 3; k++) {
      CHECK(p->box_min[k] == lo[k]);
      CHECK(p->box_max[k] == hi[k]);
    }
    float *uv = NULL;
    CHECK_STATUS(gf_pack_decode_field(p, &uv, &err), GF_ERR_ARGUMENT);
    CHECK(uv == NULL);
    gf_gimage *back = NULL;
    CHECK_OK(gf_pack_decode_gimage(p, &back, &err), &err);
    if (back) {
      double worst = 0;
      for (size_t i = 0; i < 3 * (size_t)g->size * g->size; i++) {
        double e = fabs((double)back->positions[i] - g->positions[i]);
        worst = e > worst ? e : worst;
      }
      /* Half a 16-bit step of the box (side about 2.04): 1.6e-5. */
      CHECK(worst < 2e-5);
    }
    gf_gimage_free(back);
    gf_tracer *tr = NULL;
    CHECK_OK(gf_tracer_from_pack(p, &tr, &err), &err);
    if (tr) {
      CHECK(!gf_tracer_has_field(tr));
      gf_tracer_info info;
      gf_tracer_get_info(tr, &info);
      CHECK(!info.has_field && info.field_bytes == 0);
      gf_trace_ray r = {{0, 0, 5}, {0, 0, -1}, 0, 0};
      gf_trace_hit h;
      for (int mode = 0; mode < 3; mode++) {
        CHECK_INT(gf_tracer_trace(tr, &r, (gf_lookup)mode, &h), 0);
        gf_error e2 = {0};
        CHECK_STATUS(gf_tracer_lookup(tr, "ball.gfp", &r, (gf_lookup)mode, &h, &e2),
                     GF_ERR_UNSUPPORTED);
        CHECK(strstr(e2.message, "ball.gfp: ") == e2.message && strstr(e2.message, "no field"));
        CHECK_INT(h.hit, 0);
      }
    }
    gf_tracer_free(tr);
  }
  gf_pack_free(p);
  /* n = 0 with a field section, or n > 0 without one, is refused. */
  if (d) {
    unsigned char *bad = malloc(size);
    memcpy(bad, d, size);
    put32(bad + 24, 4);
    reseal(bad, entry_of(bad, GF_PACK_POSITIONS));
    expect_refused(bad, size, "needs a field_uv");
    free(bad);
  }
  gf_free(d);
  /* The same image with a field: the sparse pack refuses n = 0. */
  gf_field *f = NULL;
  gf_tracer *tr = NULL;
  CHECK_OK(tu_tracer_build(g, 3, &f, &tr, &err), &err);
  d = f ? build(g, f, 0, 0, -1, &size, &rep) : NULL;
  if (d) {
    put32(d + 24, 0);
    reseal(d, entry_of(d, GF_PACK_POSITIONS));
    expect_refused(d, size, "holds a field");
  }
  gf_free(d);
  gf_tracer_free(tr);
  gf_field_free(f);
  gf_gimage_free(g);
}

int main(void) {
  /* 3 modes x 2 encodings x (12000 + 8000) rays = 120K ray pairs. */
  test_sparse_equals_dense(4, 12000);
  test_sparse_equals_dense(5, 8000);
  test_corrupt_index();
  test_no_field();
  return gf_test_finish("test_sparse");
}
