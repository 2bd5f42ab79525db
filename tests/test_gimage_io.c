/* Geometry image EXR files: exact round trips in every compression, bytes
 * that depend only on the image, and clean errors on every truncation,
 * corrupted bytes, absurd sizes and files of other kinds. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

#include "gf/gimage.h"
#include "gf/io.h"
#include "test_gimage_meshes.h"
#include "test_support.h"

static const char *scratch(const char *name) {
  static char buf[4][512];
  static int i;
  i = (i + 1) % 4;
  snprintf(buf[i], sizeof buf[i], "test_gimage_io_%s", name);
  return buf[i];
}

static void *slurp(const char *path, size_t *size) {
  void *d = NULL;
  gf_error err = {0};
  CHECK_OK(gf_read_file(path, 0, &d, size, &err), &err);
  return d;
}

static gf_gimage *sample_image(uint32_t n, int colors) {
  gf_mesh *m = gimage_synth_torus(10, 0);
  if (colors) {
    m->colors = malloc(3 * m->vertex_count * sizeof(float));
    for (size_t i = 0; i < 3 * m->vertex_count; i++)
      m->colors[i] = (float)(i % 7) / 7;
  }
  gf_gimage_options o = {0};
  o.size = n;
  gf_gimage *g = NULL;
  gf_error err = {0};
  CHECK_OK(gf_gimage_build(m, &o, &g, NULL, &err), &err);
  gf_mesh_free(m);
  return g;
}

static int same_image(const gf_gimage *a, const gf_gimage *b) {
  size_t bytes = 3 * (size_t)a->size * a->size * sizeof(float);
  if (a->size != b->size)
    return 0;
  if (memcmp(a->positions, b->positions, bytes))
    return 0;
  if (!a->normals != !b->normals || (a->normals && memcmp(a->normals, b->normals, bytes)))
    return 0;
  if (!a->colors != !b->colors || (a->colors && memcmp(a->colors, b->colors, bytes)))
    return 0;
  return a->source_hash == b->source_hash;
}

static void test_round_trip(void) {
  gf_gimage *g = sample_image(37, 1);
  gf_error err = {0};
  /* The origin is the centre of the torus's box (0 but for rounding);
   * one far away and not a float must come back bitwise too. */
  CHECK(g && fabs(g->origin[0]) < 1e-12 && fabs(g->origin[2]) < 1e-12);
  g->origin[0] = 1e7 + 0.1;
  g->origin[1] = -3.3e-3;
  for (int c = GF_GIMAGE_COMPRESSION_DEFAULT; c <= GF_GIMAGE_COMPRESSION_PIZ; c++) {
    gf_gimage_write_options wo = {0};
    wo.compression = (gf_gimage_compression)c;
    wo.software = "test 1";
    wo.seam_step = 1;
    wo.seam_aligned = 1;
    const char *path = scratch("rt.exr");
    CHECK_OK(gf_gimage_write(path, g, &wo, &err), &err);
    gf_gimage *r = NULL;
    CHECK_OK(gf_gimage_read(path, &r, &err), &err);
    if (r) {
      CHECK(same_image(g, r));
      for (int k = 0; k < 3; k++) {
        CHECK_NEAR(r->bbox_min[k], g->bbox_min[k], 0);
        CHECK_NEAR(r->bbox_max[k], g->bbox_max[k], 0);
        CHECK(memcmp(&r->origin[k], &g->origin[k], sizeof(double)) == 0);
      }
    }
    gf_gimage_free(r);
    size_t size;
    void *d = slurp(path, &size);
    gf_exr_info info;
    CHECK_OK(gf_exr_read_info(d, size, path, &info, &err), &err);
    CHECK(info.is_gimage && info.has_normals && info.has_colors);
    CHECK_INT(info.width, 37);
    CHECK_INT(info.channel_count, 9);
    CHECK_INT(info.gimage_version, GF_GIMAGE_FORMAT_VERSION);
    CHECK_INT(info.gimage_size, 37);
    CHECK_INT(info.seam_step, 1);
    CHECK_INT(info.seam_aligned, 1);
    CHECK_INT(info.field_n, -1);
    CHECK(info.has_source_hash && info.source_hash == g->source_hash);
    CHECK(strcmp(info.software, "test 1") == 0);
    CHECK(info.has_bounds && info.bounds_min[0] == (float)g->bbox_min[0]);
    CHECK(info.has_origin == 1 && info.origin[0] == g->origin[0] && info.origin[1] == g->origin[1]);
    /* channels come sorted by name */
    CHECK(strcmp(info.channels[0], "B") == 0 && strcmp(info.channels[8], "R") == 0);
    gf_free(d);
  }
  /* Positions only. */
  free(g->normals), free(g->colors);
  g->normals = g->colors = NULL;
  CHECK_OK(gf_gimage_write(scratch("p.exr"), g, NULL, &err), &err);
  gf_gimage *r = NULL;
  CHECK_OK(gf_gimage_read(scratch("p.exr"), &r, &err), &err);
  CHECK(r && same_image(g, r));
  gf_gimage_free(r);
  gf_gimage_free(g);
}

static void test_deterministic_bytes(void) {
  gf_gimage *g = sample_image(40, 0);
  gf_error err = {0};
  CHECK_OK(gf_gimage_write(scratch("a.exr"), g, NULL, &err), &err);
  CHECK_OK(gf_gimage_write(scratch("b.exr"), g, NULL, &err), &err);
  size_t sa, sb;
  void *a = slurp(scratch("a.exr"), &sa), *b = slurp(scratch("b.exr"), &sb);
  CHECK(sa == sb && memcmp(a, b, sa) == 0);
  gf_free(a), gf_free(b);
  gf_gimage_free(g);
}

static void expect_read_fails(const void *data, size_t size, const char *what) {
  gf_gimage *g = (gf_gimage *)1;
  gf_error err = {0};
  gf_status s = gf_gimage_read_memory(data, size, what, &g, &err);
  gf_test_checks++;
  if (s == GF_OK)
    gf_test_fail(__FILE__, __LINE__, "%s: read succeeded", what);
  CHECK(g == NULL);
  CHECK(err.message[0] != 0);
  gf_gimage_free(s == GF_OK ? g : NULL);
}

static void test_truncated_and_corrupt(void) {
  gf_gimage *g = sample_image(21, 0);
  gf_error err = {0};
  gf_gimage_write_options wo = {0};
  wo.compression = GF_GIMAGE_COMPRESSION_ZIP;
  CHECK_OK(gf_gimage_write(scratch("t.exr"), g, &wo, &err), &err);
  size_t size;
  unsigned char *d = slurp(scratch("t.exr"), &size);
  int before = gf_test_failed;
  for (size_t len = 0; len < size; len++) {
    expect_read_fails(d, len, "truncated");
    if (gf_test_failed > before + 3)
      break; /* one report is enough */
  }
  /* Flip each byte in turn: either a clean error, or an image whose
   * values are all finite. */
  unsigned char *c = malloc(size);
  size_t ok = 0, failed = 0;
  for (size_t i = 0; i < size; i++) {
    memcpy(c, d, size);
    c[i] ^= 0x5a;
    gf_gimage *r = NULL;
    gf_error e2 = {0};
    if (gf_gimage_read_memory(c, size, "flipped", &r, &e2) == GF_OK) {
      ok++;
      for (size_t k = 0; k < 3 * (size_t)r->size * r->size; k++)
        if (!isfinite(r->positions[k])) {
          gf_test_fail(__FILE__, __LINE__, "byte %zu: non-finite position accepted", i);
          break;
        }
      gf_gimage_free(r);
    } else {
      failed++;
      CHECK(r == NULL);
    }
  }
  printf("byte flips: %zu read, %zu rejected\n", ok, failed);
  CHECK(failed > 0);
  free(c);
  gf_free(d);
  gf_gimage_free(g);
}

/* Writes an EXR with OpenEXR directly: w x h FLOAT channels, with no
 * gf attributes unless asked. */
static int64_t raw_write(exr_const_context_t ctxt, void *user, const void *buf, uint64_t sz,
                         uint64_t off, exr_stream_error_func_ptr_t ecb) {
  FILE *fp = user;
  (void)ctxt, (void)ecb;
  if (fseek(fp, (long)off, SEEK_SET))
    return -1;
  return (int64_t)fwrite(buf, 1, sz, fp);
}

static int plain_origin; /* 1: a gfOrigin v3d; 2: a v3f one; 3: NaN */
static exr_pixel_type_t plain_type = EXR_PIXEL_FLOAT;

static void write_plain_exr(const char *path, int w, int h, const char **names, int nch,
                            int field_n) {
  FILE *fp = fopen(path, "w+b");
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = fp;
  init.write_fn = raw_write;
  exr_context_t ctx = NULL;
  int part = 0;
  CHECK(exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init) == EXR_ERR_SUCCESS);
  CHECK(exr_add_part(ctx, "x", EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS);
  CHECK(exr_initialize_required_attr_simple(ctx, part, w, h, EXR_COMPRESSION_NONE) ==
        EXR_ERR_SUCCESS);
  for (int c = 0; c < nch; c++)
    exr_add_channel(ctx, part, names[c], plain_type, EXR_PERCEPTUALLY_LINEAR, 1, 1);
  if (field_n > 0)
    exr_attr_set_int(ctx, part, "gfFieldN", field_n);
  if (plain_origin == 1) {
    exr_attr_v3d_t o = {{{1e7, 2, 3}}};
    exr_attr_set_v3d(ctx, part, "gfOrigin", &o);
  } else if (plain_origin == 2) { /* the wrong type */
    exr_attr_v3f_t o = {{{1, 2, 3}}};
    exr_attr_set_v3f(ctx, part, "gfOrigin", &o);
  } else if (plain_origin == 3) {
    exr_attr_v3d_t o = {{{1, NAN, 3}}};
    exr_attr_set_v3d(ctx, part, "gfOrigin", &o);
  }
  CHECK(exr_write_header(ctx) == EXR_ERR_SUCCESS);
  float *buf = calloc((size_t)w * h, sizeof(float));
  int32_t lines = 1;
  exr_get_scanlines_per_chunk(ctx, part, &lines);
  exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
  for (int y = 0; y < h; y += lines) {
    exr_chunk_info_t ci;
    exr_write_scanline_chunk_info(ctx, part, y, &ci);
    if (y == 0)
      exr_encoding_initialize(ctx, part, &ci, &enc);
    else
      exr_encoding_update(ctx, part, &ci, &enc);
    for (int c = 0; c < enc.channel_count; c++) {
      enc.channels[c].encode_from_ptr = (const uint8_t *)(buf + (size_t)y * w);
      enc.channels[c].user_pixel_stride = 4;
      enc.channels[c].user_line_stride = 4 * w;
      enc.channels[c].user_data_type =
          plain_type == EXR_PIXEL_UINT ? EXR_PIXEL_UINT : EXR_PIXEL_FLOAT;
      enc.channels[c].user_bytes_per_element = 4;
    }
    if (y == 0)
      exr_encoding_choose_default_routines(ctx, part, &enc);
    exr_encoding_run(ctx, part, &enc);
  }
  exr_encoding_destroy(ctx, &enc);
  exr_finish(&ctx);
  fclose(fp);
  free(buf);
}

static void test_other_files(void) {
  gf_error err = {0};
  gf_gimage *g = NULL;
  /* A geometry field is told apart. */
  const char *uv[2] = {"U", "V"};
  write_plain_exr(scratch("field.exr"), 24, 24, uv, 2, 2);
  CHECK_STATUS(gf_gimage_read(scratch("field.exr"), &g, &err), GF_ERR_FORMAT);
  CHECK(strstr(err.message, "geometry field") != NULL);
  size_t size;
  void *d = slurp(scratch("field.exr"), &size);
  gf_exr_info info;
  CHECK_OK(gf_exr_read_info(d, size, "field", &info, &err), &err);
  CHECK(!info.is_gimage);
  CHECK_INT(info.field_n, 2);
  gf_free(d);
  /* Not square. */
  const char *p[3] = {"P.X", "P.Y", "P.Z"};
  write_plain_exr(scratch("rect.exr"), 10, 12, p, 3, 0);
  CHECK_STATUS(gf_gimage_read(scratch("rect.exr"), &g, &err), GF_ERR_FORMAT);
  CHECK(strstr(err.message, "10 x 12") != NULL);
  /* A plain P.* image without gf attributes reads (as version 1.0), with
   * origin 0. */
  write_plain_exr(scratch("plain.exr"), 5, 5, p, 3, 0);
  CHECK_OK(gf_gimage_read(scratch("plain.exr"), &g, &err), &err);
  CHECK(g && g->size == 5 && g->source_hash == 0);
  CHECK(g && g->origin[0] == 0 && g->origin[1] == 0 && g->origin[2] == 0);
  gf_gimage_free(g);
  g = NULL;
  /* gfOrigin: a finite v3d, or the file is refused. */
  plain_origin = 1;
  write_plain_exr(scratch("origin.exr"), 5, 5, p, 3, 0);
  CHECK_OK(gf_gimage_read(scratch("origin.exr"), &g, &err), &err);
  CHECK(g && g->origin[0] == 1e7 && g->origin[1] == 2 && g->origin[2] == 3);
  gf_gimage_free(g);
  g = NULL;
  for (plain_origin = 2; plain_origin <= 3; plain_origin++) {
    write_plain_exr(scratch("origin.exr"), 5, 5, p, 3, 0);
    CHECK_STATUS(gf_gimage_read(scratch("origin.exr"), &g, &err), GF_ERR_FORMAT);
    CHECK(strstr(err.message, "gfOrigin") != NULL);
  }
  plain_origin = 0;
  /* HALF channels widen to float; UINT ones are refused. */
  plain_type = EXR_PIXEL_HALF;
  write_plain_exr(scratch("half.exr"), 6, 6, p, 3, 0);
  CHECK_OK(gf_gimage_read(scratch("half.exr"), &g, &err), &err);
  CHECK(g && g->size == 6);
  gf_gimage_free(g);
  g = NULL;
  plain_type = EXR_PIXEL_UINT;
  write_plain_exr(scratch("uint.exr"), 6, 6, p, 3, 0);
  CHECK_STATUS(gf_gimage_read(scratch("uint.exr"), &g, &err), GF_ERR_FORMAT);
  CHECK(strstr(err.message, "not FLOAT or HALF") != NULL);
  plain_type = EXR_PIXEL_FLOAT;
  /* Only N.X of the normals. */
  const char *pn[4] = {"N.X", "P.X", "P.Y", "P.Z"};
  write_plain_exr(scratch("partial.exr"), 5, 5, pn, 4, 0);
  CHECK_STATUS(gf_gimage_read(scratch("partial.exr"), &g, &err), GF_ERR_FORMAT);
  /* Not EXR at all, empty, missing. */
  CHECK_STATUS(gf_gimage_read_memory("hello world", 11, "text", &g, &err), GF_ERR_FORMAT);
  CHECK_STATUS(gf_gimage_read_memory("", 0, "empty", &g, &err), GF_ERR_FORMAT);
  CHECK_STATUS(gf_gimage_read(scratch("no-such.exr"), &g, &err), GF_ERR_IO);
}

/* A header that claims a huge data window over a tiny file must be refused
 * before anything that size is allocated. */
static void test_absurd_sizes(void) {
  gf_gimage *g = sample_image(9, 0);
  gf_error err = {0};
  gf_gimage_write_options wo = {0};
  wo.compression = GF_GIMAGE_COMPRESSION_NONE;
  CHECK_OK(gf_gimage_write(scratch("s.exr"), g, &wo, &err), &err);
  gf_gimage_free(g);
  size_t size;
  unsigned char *d = slurp(scratch("s.exr"), &size);
  /* dataWindow: "dataWindow\0box2i\0" then a 4-byte size and 4 int32 */
  unsigned char *at = NULL;
  for (size_t i = 0; i + 17 < size; i++)
    if (memcmp(d + i, "dataWindow\0box2i\0", 17) == 0)
      at = d + i + 17 + 4;
  CHECK(at != NULL);
  if (at) {
    int32_t big[4][4] = {{0, 0, 8191, 8191},
                         {0, 0, 99999, 99999},
                         {0, 0, 8, 2000000000},
                         {-2000000000, 0, 2000000000, 8}};
    for (int k = 0; k < 4; k++) {
      unsigned char *c = malloc(size);
      memcpy(c, d, size);
      memcpy(c + (at - d), big[k], 16);
      gf_gimage *r = NULL;
      gf_status s = gf_gimage_read_memory(c, size, "absurd", &r, &err);
      gf_test_checks++;
      if (s == GF_OK)
        gf_test_fail(__FILE__, __LINE__, "absurd window %d accepted", k);
      gf_gimage_free(r);
      free(c);
    }
  }
  gf_free(d);
}

int main(void) {
  test_round_trip();
  test_deterministic_bytes();
  test_truncated_and_corrupt();
  test_other_files();
  test_absurd_sizes();
  return gf_test_finish("test_gimage_io");
}
