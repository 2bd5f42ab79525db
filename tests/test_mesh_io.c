/* Mesh input and output: every reader on real and synthetic files, the
 * writers' round trips, and untrusted input (the tests/bad corpus, every
 * truncation and many corruptions of small valid files). */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "synthetic.h"
#include "test_support.h"

#ifndef GF_DRC_DIR
#define GF_DRC_DIR "."
#endif

static char scratch[4096];

static const char *tmp_path(const char *name) {
  return gf_test_path(scratch, name);
}

static void *read_bytes(const char *path, size_t *n) {
  void *d = NULL;
  gf_error err = {0};
  if (gf_read_file(path, 0, &d, n, &err) != GF_OK)
    return NULL;
  return d;
}

/* Reads `text` from memory with the given format (0: sniff). */
static gf_status read_text(const char *text, gf_mesh_format format, gf_mesh **m, gf_error *err) {
  gf_mesh_read_options o = {0};
  o.format = format;
  return gf_mesh_read_memory(text, strlen(text), "t", &o, m, err);
}

static int contains(const char *s, const char *frag) {
  return strstr(s, frag) != NULL;
}

/* ---- names and sniffing ------------------------------------------------ */

static void test_names(void) {
  int ok = -1;
  CHECK_INT(gf_mesh_format_from_name("obj", &ok), GF_MESH_FORMAT_OBJ);
  CHECK_INT(ok, 1);
  CHECK_INT(gf_mesh_format_from_name("PLY", &ok), GF_MESH_FORMAT_PLY);
  CHECK_INT(gf_mesh_format_from_name("draco", &ok), GF_MESH_FORMAT_DRACO);
  CHECK_INT(gf_mesh_format_from_name("drc", &ok), GF_MESH_FORMAT_DRACO);
  CHECK_INT(gf_mesh_format_from_name("3ds", &ok), GF_MESH_FORMAT_AUTO);
  CHECK_INT(ok, 0);
  for (int f = GF_MESH_FORMAT_OBJ; f <= GF_MESH_FORMAT_DRACO; f++) {
    CHECK_INT(gf_mesh_format_from_name(gf_mesh_format_name((gf_mesh_format)f), &ok), f);
    CHECK_INT(ok, 1);
  }
  CHECK(strcmp(gf_mesh_format_name(GF_MESH_FORMAT_AUTO), "auto") == 0);
  CHECK_INT(gf_mesh_format_from_path("a/b/mesh.OBJ"), GF_MESH_FORMAT_OBJ);
  CHECK_INT(gf_mesh_format_from_path("x.drc"), GF_MESH_FORMAT_DRACO);
  CHECK_INT(gf_mesh_format_from_path("x.stl"), GF_MESH_FORMAT_STL);
  CHECK_INT(gf_mesh_format_from_path("noext"), GF_MESH_FORMAT_AUTO);
  CHECK_INT(gf_mesh_format_from_path("dir.obj/file"), GF_MESH_FORMAT_AUTO);
  CHECK_INT(gf_mesh_format_from_path("x.auto"), GF_MESH_FORMAT_AUTO);
}

static void test_sniff(void) {
  static const struct {
    const char *text;
    gf_mesh_format format;
  } cases[] = {
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", GF_MESH_FORMAT_OBJ},
      {"# header\n\nmtllib a.mtl\no thing\nv 0 0 0\n", GF_MESH_FORMAT_OBJ},
      {"ply\nformat ascii 1.0\n", GF_MESH_FORMAT_PLY},
      {"ply\r\nformat ascii 1.0\r\n", GF_MESH_FORMAT_PLY},
      {"OFF\n3 1 0\n", GF_MESH_FORMAT_OFF},
      {"OFF 3 1 0\n", GF_MESH_FORMAT_OFF},
      {"# comment\nCOFF\n", GF_MESH_FORMAT_OFF},
      {"NOFF\n", GF_MESH_FORMAT_OFF},
      {"STCNOFF\n", GF_MESH_FORMAT_OFF},
      {"solid cube\nfacet normal 0 0 1\n", GF_MESH_FORMAT_STL},
      {"DRACO\x02\x02", GF_MESH_FORMAT_DRACO},
      {"hello world\n", GF_MESH_FORMAT_AUTO},
      {"OFFICE\n", GF_MESH_FORMAT_AUTO},
      {"# only comments\n", GF_MESH_FORMAT_AUTO},
      {"plyx\n", GF_MESH_FORMAT_AUTO},
      {"", GF_MESH_FORMAT_AUTO},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    gf_mesh_format f = gf_mesh_format_sniff(cases[i].text, strlen(cases[i].text));
    if (f != cases[i].format)
      gf_test_fail(__FILE__, __LINE__, "sniff case %zu: got %s", i, gf_mesh_format_name(f));
    gf_test_checks++;
  }
  /* A binary STL whose header starts with "solid" is still binary: its size
   * matches its count. */
  unsigned char stl[84 + 50] = {0};
  memcpy(stl, "solid but binary", 16);
  stl[80] = 1;
  CHECK_INT(gf_mesh_format_sniff(stl, sizeof stl), GF_MESH_FORMAT_STL);
  stl[80] = 2; /* count no longer matches: "solid" makes it ASCII STL */
  CHECK_INT(gf_mesh_format_sniff(stl, sizeof stl), GF_MESH_FORMAT_STL);
  memcpy(stl, "xolid", 5);
  CHECK_INT(gf_mesh_format_sniff(stl, sizeof stl), GF_MESH_FORMAT_AUTO);
  unsigned char bin[300];
  for (int i = 0; i < 300; i++)
    bin[i] = (unsigned char)(i * 7);
  CHECK_INT(gf_mesh_format_sniff(bin, sizeof bin), GF_MESH_FORMAT_AUTO);
}

/* ---- real meshes ------------------------------------------------------- */

/* The first "v" line of an OBJ, or the first vertex of an OFF, parsed with
 * strtof: OpenMesh's readers parse float. */
static int first_vertex(const char *text, int off, double p[3]) {
  const char *s = text;
  if (off) {
    s = strchr(s, '\n'); /* OFF */
    if (!s)
      return 0;
    s = strchr(s + 1, '\n'); /* counts */
    if (!s)
      return 0;
  } else {
    while (s && strncmp(s, "v ", 2) != 0) {
      s = strchr(s, '\n');
      if (s)
        s++;
    }
    if (!s)
      return 0;
    s += 1;
  }
  char *e;
  for (int k = 0; k < 3; k++) {
    p[k] = strtod(s, &e);
    if (e == s)
      return 0;
    s = e;
  }
  return 1;
}

static void check_mesh_file(const char *path, size_t vertices, size_t faces, int uv) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_read(path, NULL, &m, &err), &err);
  if (!m)
    return;
  if (m->vertex_count != vertices || m->face_count != faces)
    gf_test_fail(__FILE__, __LINE__, "%s: %zu vertices, %zu faces; expected %zu, %zu", path,
                 m->vertex_count, m->face_count, vertices, faces);
  gf_test_checks++;
  CHECK_INT(m->uv != NULL, uv);
  size_t bad = 0;
  for (size_t i = 0; i < 3 * m->face_count; i++)
    bad += m->faces[i] >= m->vertex_count;
  CHECK_INT(bad, 0);
  size_t n;
  char *text = read_bytes(path, &n);
  double p[3];
  int off = strstr(path, ".off") != NULL;
  if (text && first_vertex(text, off, p)) {
    CHECK(m->positions[0] == p[0] && m->positions[1] == p[1] && m->positions[2] == p[2]);
  }
  gf_free(text);
  gf_mesh_free(m);
}

static void test_real_meshes(void) {
  /* The meshes in tests/data (their counts: tests/data/expected.json). */
  static const struct {
    const char *name;
    size_t vertices, faces; /* vertices as stored (v lines), faces */
    int uv;
  } meshes[] = {
      {"closed-spot.obj", 11533, 23062, 0},
      {"dirty-spider.obj", 762, 1368, 1},
      {"dirty-wuson.obj", 2117, 3732, 1},
      {"disk-mountain.obj", 25600, 50562, 0},
      {"genus-bob.obj", 5344, 10688, 1},
      {"disk-mannequin-devil.off", 12977, 25888, 0},
      {"holes-face-mask.off", 4291, 8288, 0},
  };
  for (size_t i = 0; i < sizeof meshes / sizeof meshes[0]; i++)
    check_mesh_file(gf_test_path(GF_TEST_DATA, meshes[i].name), meshes[i].vertices,
                    meshes[i].faces, meshes[i].uv);
  /* Bob's texture seams split vt, not v: vertices get conflicting uv. */
  gf_mesh *m = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_read(gf_test_path(GF_TEST_DATA, "genus-bob.obj"), NULL, &m, &err), &err);
  if (m) {
    CHECK(m->uv_conflicts > 0 && m->uv_conflicts < m->vertex_count);
    CHECK(m->normals != NULL);
    double lo = 1, hi = 0;
    for (size_t v = 0; v < 2 * m->vertex_count; v++) {
      if (m->uv[v] < lo)
        lo = m->uv[v];
      if (m->uv[v] > hi)
        hi = m->uv[v];
    }
    CHECK(lo >= 0 && hi <= 1 && hi > lo);
  }
  gf_mesh_free(m);
}

/* ---- text parsing details ---------------------------------------------- */

static void test_obj_details(void) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  /* Quads become fans; negative indices count back; vt per corner, first kept. */
  const char *quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                     "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
                     "f 1/1 2/2 3/3 4/4\nf -4/5 5/2 -3/3 # comment 4\n";
  CHECK_OK(read_text(quad, 0, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 5);
    CHECK_INT(m->face_count, 3);
    const uint32_t want[9] = {0, 1, 2, 0, 2, 3, 1, 4, 2};
    CHECK(memcmp(m->faces, want, sizeof want) == 0);
    CHECK(m->uv != NULL);
    if (m->uv) {
      CHECK(m->uv[2 * 1] == 1 && m->uv[2 * 1 + 1] == 0); /* vertex 2: first vt 2 kept */
      CHECK_INT(m->uv_conflicts, 1);                     /* vertex 2 got vt 5 later */
    }
  }
  gf_mesh_free(m);

  /* Faces that repeat a vertex are kept as stored, in order. */
  CHECK_OK(
      read_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 2 3\nf 3 3 3\nf 3 2 1\n", 0, &m, &err),
      &err);
  if (m) {
    CHECK_INT(m->face_count, 5);
    const uint32_t want[15] = {0, 1, 2, 0, 1, 1, 0, 1, 2, 2, 2, 2, 2, 1, 0};
    CHECK(m->face_count == 5 && memcmp(m->faces, want, sizeof want) == 0);
  }
  gf_mesh_free(m);

  /* Unreferenced vertices are kept; vertex colours and normals per vertex. */
  CHECK_OK(read_text("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 9 9 9 1 1 1\n"
                     "vn 0 0 1\nf 1//1 2//1 3//1\n",
                     0, &m, &err),
           &err);
  if (m) {
    CHECK_INT(m->vertex_count, 4);
    CHECK(m->colors != NULL && m->normals != NULL);
    if (m->colors)
      CHECK(m->colors[0] == 1 && m->colors[4] == 1 && m->colors[8] == 1);
    if (m->normals)
      CHECK(m->normals[2] == 1 && m->normals[5] == 1);
  }
  gf_mesh_free(m);

  /* mtllib is never opened (OpenMesh would read it, relative to the working
   * directory); /dev/zero would never end. */
  CHECK_OK(
      read_text("mtllib /dev/zero\nusemtl x\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 0, &m, &err),
      &err);
  CHECK(m && m->face_count == 1);
  gf_mesh_free(m);

  /* CR LF line ends and tabs. */
  CHECK_OK(read_text("v\t0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n", 0, &m, &err), &err);
  CHECK(m && m->vertex_count == 3 && m->face_count == 1);
  gf_mesh_free(m);
  CHECK_OK(read_text("ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\n"
                     "property float y\r\nproperty float z\r\nelement face 1\r\n"
                     "property list uchar int vertex_indices\r\nend_header\r\n"
                     "0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n",
                     0, &m, &err),
           &err);
  CHECK(m && m->vertex_count == 3 && m->face_count == 1);
  gf_mesh_free(m);

  /* Positions are binary64, as the text gives them (formats/mesh.md). */
  CHECK_OK(read_text("v 0.1 0.2 0.3\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 0, &m, &err), &err);
  if (m)
    CHECK(m->positions[0] == 0.1 && m->positions[2] == 0.3);
  gf_mesh_free(m);

  /* Non-finite coordinates are kept (validation counts them). */
  CHECK_OK(read_text("v nan INF -Infinity\nv 1e39 -1e39 1e-50\nv 0 1 0\nf 1 2 3\n", 0, &m, &err),
           &err);
  if (m) {
    CHECK(isnan(m->positions[0]));
    CHECK(isinf(m->positions[1]) && m->positions[1] > 0);
    CHECK(isinf(m->positions[2]) && m->positions[2] < 0);
    CHECK(m->positions[3] == 1e39 && m->positions[4] == -1e39 && m->positions[5] == 1e-50);
    CHECK(m->positions[7] == 1);
  }
  gf_mesh_free(m);

  static const struct {
    const char *text, *fragment;
  } bad[] = {
      {"v 0 0\n", "line 1: a vertex needs 3 coordinates"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt nan 0\nf 1 2 3\n", "line 4: texture coordinate value 'nan'"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0\nf 1 2 3\n", "line 4: 'vn' needs 3 values"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n", "line 4: face corner '3/1/1/1'"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n", "line 4: face corner"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3//4\n", "normal index 4"},
      {"v 0 0 0 1 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", NULL}, /* 5 values: no colour, fine */
      {"v 0 0 0 a b c\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "line 1: vertex colour 'a'"},
      {"vt 0 0\n", "no vertices"},
      {"v 0x10 0 0\n", "line 1: coordinate '0x10' is not a number"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    gf_status s = read_text(bad[i].text, GF_MESH_FORMAT_OBJ, &m, &err);
    gf_mesh_free(m);
    m = NULL;
    if (bad[i].fragment ? (s != GF_ERR_FORMAT || !contains(err.message, bad[i].fragment))
                        : s != GF_OK)
      gf_test_fail(__FILE__, __LINE__, "OBJ case %zu: %s: %s", i, gf_status_string(s), err.message);
    gf_test_checks++;
  }
}

static void test_ply_details(void) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  /* Extra properties, lists and elements are skipped; texture_u/v are uv;
   * colours of any type become [0,1]; quads become fans. */
  const char *ascii =
      "ply\nformat ascii 1.0\ncomment made by hand\nobj_info x\n"
      "element material 1\nproperty list uchar float data\n"
      "element vertex 4\nproperty double x\nproperty double y\nproperty double z\n"
      "property float quality\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "property float texture_u\nproperty float texture_v\n"
      "property uchar red\nproperty uchar green\nproperty ushort blue\n"
      "element face 1\nproperty list uchar float texcoord\nproperty list uchar int vertex_indices\n"
      "property uchar flags\nelement edge 1\nproperty int vertex1\n"
      "end_header\n"
      "3 1 2 3\n"
      "0 0 0 9 0 0 1 0 0 255 0 0\n"
      "1 0 0 9 0 0 1 1 0 0 255 0\n"
      "1 1 0 9 0 0 1 1 1 0 0 65535\n"
      "0 1 nan 9 0 0 1 0 1 51 51 51\n"
      "2 0.5 0.5 4 0 1 2 3 7\n"
      "0\n";
  CHECK_OK(read_text(ascii, 0, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 4);
    CHECK_INT(m->face_count, 2);
    CHECK(m->uv && m->normals && m->colors);
    if (m->uv)
      CHECK(m->uv[2] == 1 && m->uv[5] == 1 && m->uv[6] == 0);
    if (m->normals)
      CHECK(m->normals[2] == 1);
    if (m->colors) {
      CHECK(m->colors[0] == 1 && m->colors[4] == 1 && m->colors[8] == 1);
      CHECK_NEAR(m->colors[9], 0.2, 1e-6);
    }
    CHECK(isnan(m->positions[11]));
    const uint32_t want[6] = {0, 1, 2, 0, 2, 3};
    CHECK(memcmp(m->faces, want, sizeof want) == 0);
  }
  gf_mesh_free(m);

  /* Big-endian binary with double positions: kept in binary64. */
  unsigned char buf[512];
  const char *head = "ply\nformat binary_big_endian 1.0\nelement vertex 3\n"
                     "property double x\nproperty double y\nproperty double z\n"
                     "element face 1\nproperty list uchar ushort vertex_indices\nend_header\n";
  size_t n = strlen(head);
  memcpy(buf, head, n);
  const double xyz[9] = {0.1, 0, 0, 1, 0, 0, 0, 1, 0};
  for (int i = 0; i < 9; i++) {
    uint64_t u;
    memcpy(&u, &xyz[i], 8);
    for (int b = 0; b < 8; b++)
      buf[n++] = (unsigned char)(u >> (56 - 8 * b));
  }
  buf[n++] = 3;
  for (int i = 0; i < 3; i++)
    buf[n++] = 0, buf[n++] = (unsigned char)(2 - i);
  gf_mesh_read_options o = {0};
  CHECK_OK(gf_mesh_read_memory(buf, n, "be.ply", &o, &m, &err), &err);
  if (m) {
    CHECK(m->positions[0] == 0.1); /* a float64 property keeps its binary64 value */
    CHECK(m->faces[0] == 2 && m->faces[1] == 1 && m->faces[2] == 0);
  }
  gf_mesh_free(m);
  /* Cut one byte: truncated, with the offset. */
  CHECK_STATUS(gf_mesh_read_memory(buf, n - 1, "be.ply", &o, &m, &err), GF_ERR_FORMAT);
  CHECK(contains(err.message, "be.ply: byte "));

  static const struct {
    const char *text, *fragment;
    gf_status status;
  } bad[] = {
      {"ply\nformat ascii 2.0\nend_header\n", "PLY version", GF_ERR_UNSUPPORTED},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element",
       GF_ERR_FORMAT},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n"
       "0 0\n",
       "no 'z' property", GF_ERR_FORMAT},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n0 0 zz\n",
       "line 8: 'zz' is not a number", GF_ERR_FORMAT},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
       "face 0 has 2 vertices", GF_ERR_FORMAT},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n",
       "not an integer of its type", GF_ERR_FORMAT},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
       "property float z\nend_header\n0 0 0\n",
       "appears twice", GF_ERR_FORMAT},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\nend_header\n",
       "exceed the limit", GF_ERR_LIMIT},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    gf_status s = read_text(bad[i].text, GF_MESH_FORMAT_PLY, &m, &err);
    gf_mesh_free(m);
    m = NULL;
    if (s != bad[i].status || !contains(err.message, bad[i].fragment))
      gf_test_fail(__FILE__, __LINE__, "PLY case %zu: %s: %s", i, gf_status_string(s), err.message);
    gf_test_checks++;
  }
}

static void test_off_stl_details(void) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  /* Comments, counts on the header line, colours after vertices and faces,
   * a quad, and a NaN. */
  CHECK_OK(read_text("# made by hand\nCOFF 4 2 0 # counts\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                     "1 1 0 0 0 255 255\n0 1 nan 1 1 1 255\n"
                     "3 0 1 2 255 0 0\n4 0 1 2 3\n",
                     0, &m, &err),
           &err);
  if (m) {
    CHECK_INT(m->vertex_count, 4);
    CHECK_INT(m->face_count, 3);
    CHECK(isnan(m->positions[11]));
    CHECK(m->faces[3] == 0 && m->faces[8] == 3);
  }
  gf_mesh_free(m);
  CHECK_OK(read_text("OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 0, &m, &err), &err);
  CHECK(m && m->face_count == 1);
  gf_mesh_free(m);
  CHECK_STATUS(read_text("4OFF\n3 1 0\n", 0, &m, &err), GF_ERR_UNSUPPORTED);
  CHECK_STATUS(read_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", 0, &m, &err), GF_ERR_FORMAT);
  CHECK(contains(err.message, "line 6: face 0 has '2' vertices"));

  /* ASCII STL: vertices are welded by position (OpenMesh's STL reader). */
  const char *stl = "solid two\n"
                    "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n"
                    "  vertex 1 1 0\n endloop\nendfacet\n"
                    "FACET NORMAL 0 0 1\n OUTER LOOP\n  VERTEX 0 0 0\n  VERTEX 1 1 0\n"
                    "  VERTEX 0 1 0\n ENDLOOP\nENDFACET\nendsolid two\n";
  CHECK_OK(read_text(stl, 0, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 4);
    CHECK_INT(m->face_count, 2);
  }
  gf_mesh_free(m);
  CHECK_STATUS(read_text("solid x\nendsolid x\n", 0, &m, &err), GF_ERR_FORMAT);
  CHECK(contains(err.message, "no triangles"));

  /* Binary STL with a wrong count, read as STL on request. */
  size_t n;
  void *d = read_bytes(gf_test_path(GF_TEST_BAD, "count-mismatch.stl"), &n);
  CHECK(d != NULL);
  if (d) {
    gf_mesh_read_options o = {GF_MESH_FORMAT_STL, 0, 0, NULL, 0};
    CHECK_STATUS(gf_mesh_read_memory(d, n, "c.stl", &o, &m, &err), GF_ERR_FORMAT);
    CHECK(
        contains(err.message, "c.stl: byte 80: binary STL of 1000 triangles must be 50084 bytes"));
  }
  gf_free(d);
}

/* ---- writing ----------------------------------------------------------- */

static gf_mesh *attributed_grid(int n, int attr) {
  gf_mesh *g = gf_synth_grid(n, n), *m = NULL;
  if (!g)
    return NULL;
  if (gf_mesh_create(g->vertex_count, g->face_count, (unsigned)attr, &m, NULL) != GF_OK) {
    gf_mesh_free(g);
    return NULL;
  }
  memcpy(m->positions, g->positions, 3 * g->vertex_count * sizeof(double));
  memcpy(m->faces, g->faces, 3 * g->face_count * sizeof(uint32_t));
  for (size_t v = 0; v < m->vertex_count; v++) {
    double *p = m->positions + 3 * v;
    p[2] = p[0] * p[1]; /* a dyadic rational: exact in float */
    if (m->uv)
      m->uv[2 * v] = p[0], m->uv[2 * v + 1] = 1 - p[1];
    if (m->normals)
      m->normals[3 * v + 2] = 1, m->normals[3 * v] = (float)(v % 3) * 0.25f;
    if (m->colors)
      for (int k = 0; k < 3; k++)
        m->colors[3 * v + k] = (float)((v * 37 + (size_t)k * 11) % 256) / 255;
  }
  gf_mesh_free(g);
  return m;
}

static int same_bytes(const char *a, const char *b) {
  size_t na, nb;
  char *x = read_bytes(a, &na), *y = read_bytes(b, &nb);
  int same = x && y && na == nb && memcmp(x, y, na) == 0;
  gf_free(x);
  gf_free(y);
  return same;
}

static void check_round_trip(const gf_mesh *m, const char *name, gf_mesh_format format,
                             int binary) {
  gf_error err = {0};
  gf_mesh_write_options wo = {format, binary, "round trip\ntest"};
  const char *path = tmp_path(name);
  CHECK_OK(gf_mesh_write(path, m, &wo, &err), &err);
  gf_mesh *r = NULL;
  CHECK_OK(gf_mesh_read(path, NULL, &r, &err), &err);
  if (!r)
    return;
  CHECK_INT(r->vertex_count, m->vertex_count);
  CHECK_INT(r->face_count, m->face_count);
  CHECK(memcmp(r->faces, m->faces, 3 * m->face_count * sizeof(uint32_t)) == 0);
  CHECK(memcmp(r->positions, m->positions, 3 * m->vertex_count * sizeof(double)) == 0);
  CHECK((r->uv != NULL) == (m->uv != NULL));
  CHECK((r->normals != NULL) == (m->normals != NULL));
  CHECK((r->colors != NULL) == (m->colors != NULL));
  if (r->uv && m->uv)
    CHECK(memcmp(r->uv, m->uv, 2 * m->vertex_count * sizeof(double)) == 0);
  if (r->normals && m->normals)
    CHECK(memcmp(r->normals, m->normals, 3 * m->vertex_count * sizeof(float)) == 0);
  if (r->colors && m->colors) {
    double worst = 0;
    for (size_t i = 0; i < 3 * m->vertex_count; i++)
      worst = fmax(worst, fabs(r->colors[i] - m->colors[i]));
    CHECK(worst <= 0.5 / 255 + 1e-6);
  }
  CHECK_INT(r->uv_conflicts, 0);
  gf_mesh_free(r);
  /* Deterministic: the same bytes again. */
  char again[64];
  snprintf(again, sizeof again, "again-%s", name);
  CHECK_OK(gf_mesh_write(tmp_path(again), m, &wo, &err), &err);
  CHECK(same_bytes(path, tmp_path(again)));
}

static void test_write(void) {
  gf_error err = {0};
  static const int attrs[] = {0, GF_MESH_UV, GF_MESH_NORMAL, GF_MESH_UV | GF_MESH_NORMAL,
                              GF_MESH_UV | GF_MESH_NORMAL | GF_MESH_COLOR};
  for (size_t a = 0; a < sizeof attrs / sizeof attrs[0]; a++) {
    gf_mesh *m = attributed_grid(8, attrs[a]);
    CHECK(m != NULL);
    if (!m)
      continue;
    char name[64];
    snprintf(name, sizeof name, "rt%zu.obj", a);
    check_round_trip(m, name, GF_MESH_FORMAT_AUTO, 0);
    snprintf(name, sizeof name, "rt%zu-ascii.ply", a);
    check_round_trip(m, name, GF_MESH_FORMAT_AUTO, 0);
    snprintf(name, sizeof name, "rt%zu-binary.ply", a);
    check_round_trip(m, name, GF_MESH_FORMAT_PLY, 1);
    gf_mesh_free(m);
  }

  /* Shortest round-trip text; doubles come back as OpenMesh's float32. */
  gf_mesh *m = gf_synth_grid(1, 1);
  if (m) {
    m->positions[0] = 0.1;
    m->positions[1] = 1.0 / 3;
    m->positions[2] = -0.0;
    m->positions[3] = 1e300;
    gf_mesh_write_options wo = {GF_MESH_FORMAT_OBJ, 0, NULL};
    CHECK_OK(gf_mesh_write(tmp_path("short.obj"), m, &wo, &err), &err);
    size_t n;
    char *t = read_bytes(tmp_path("short.obj"), &n);
    CHECK(t && contains(t, "\nv 0.1 0.3333333333333333 -0\n"));
    CHECK(t && contains(t, "\nv 1e+300 0 0\n"));
    CHECK(t && contains(t, "\nf 1 2 4\n"));
    gf_free(t);
    gf_mesh *r = NULL;
    CHECK_OK(gf_mesh_read(tmp_path("short.obj"), NULL, &r, &err), &err);
    if (r) {
      /* The shortest decimals read back to the same binary64 values. */
      CHECK(r->positions[0] == 0.1 && r->positions[1] == 1.0 / 3);
      CHECK(r->positions[2] == 0 && signbit(r->positions[2]));
      CHECK(r->positions[3] == 1e300);
    }
    gf_mesh_free(r);

    /* "-" writes standard output. */
    fflush(stdout);
    int saved = dup(1);
    int fd = open(tmp_path("stdout.obj"), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    CHECK(saved >= 0 && fd >= 0);
    dup2(fd, 1);
    close(fd);
    CHECK_OK(gf_mesh_write("-", m, &wo, &err), &err);
    fflush(stdout);
    dup2(saved, 1);
    close(saved);
    CHECK(same_bytes(tmp_path("stdout.obj"), tmp_path("short.obj")));
    CHECK_STATUS(gf_mesh_write("-", m, NULL, &err), GF_ERR_ARGUMENT);

    /* Refusals leave no file, and the previous file untouched. */
    CHECK_STATUS(gf_mesh_write(tmp_path("x.off"), m, NULL, &err), GF_ERR_UNSUPPORTED);
    CHECK(!gf_test_exists(tmp_path("x.off")));
    m->faces[4] = 99;
    CHECK_STATUS(gf_mesh_write(tmp_path("short.obj"), m, NULL, &err), GF_ERR_INVALID);
    CHECK(contains(err.message, "face 1 names vertex 99 of 4"));
    CHECK(same_bytes(tmp_path("stdout.obj"), tmp_path("short.obj")));
    m->faces[4] = 1;
    CHECK_STATUS(gf_mesh_write(tmp_path("no/such/dir/x.obj"), m, NULL, &err), GF_ERR_IO);
  }
  gf_mesh_free(m);

  /* A NaN survives a text round trip (validation, not the reader, rejects it). */
  m = gf_synth_grid(2, 2);
  if (m) {
    m->positions[4] = NAN;
    CHECK_OK(gf_mesh_write(tmp_path("nan.ply"), m, NULL, &err), &err);
    gf_mesh *r = NULL;
    CHECK_OK(gf_mesh_read(tmp_path("nan.ply"), NULL, &r, &err), &err);
    CHECK(r && isnan(r->positions[4]));
    gf_mesh_free(r);
    CHECK_OK(gf_mesh_write(tmp_path("nan.obj"), m, NULL, &err), &err);
    CHECK_OK(gf_mesh_read(tmp_path("nan.obj"), NULL, &r, &err), &err);
    CHECK(r && isnan(r->positions[4]));
    gf_mesh_free(r);
  }
  gf_mesh_free(m);
}

/* ---- standard input, limits ------------------------------------------- */

static void test_stdin_and_limits(void) {
  gf_error err = {0};
  gf_mesh *m = NULL;
  const char *path = gf_test_path(GF_TEST_DATA, "holes-face-mask.off");
  CHECK(freopen(path, "rb", stdin) != NULL);
  CHECK_OK(gf_mesh_read("-", NULL, &m, &err), &err);
  CHECK(m && m->vertex_count == 4291 && m->face_count == 8288);
  gf_mesh_free(m);

  /* Every format sniffs from memory, as standard input is read. */
  static const char *files[] = {"genus-bob.obj", "holes-face-mask.off"};
  for (int i = 0; i < 2; i++) {
    size_t n;
    void *d = read_bytes(gf_test_path(GF_TEST_DATA, files[i]), &n);
    CHECK_OK(gf_mesh_read_memory(d, n, "standard input", NULL, &m, &err), &err);
    gf_mesh_free(m);
    m = NULL;
    gf_mesh_read_options o = {0, 0, 100, NULL, 0};
    CHECK_STATUS(gf_mesh_read_memory(d, n, "standard input", &o, &m, &err), GF_ERR_LIMIT);
    CHECK(contains(err.message, "standard input: line "));
    o.max_elements = 0;
    o.max_bytes = 1000;
    CHECK_STATUS(gf_mesh_read_memory(d, n, "standard input", &o, &m, &err), GF_ERR_LIMIT);
    gf_free(d);
  }
  gf_mesh_read_options o = {0, 1000, 0, NULL, 0};
  CHECK_STATUS(gf_mesh_read(path, &o, &m, &err), GF_ERR_LIMIT);
  CHECK_STATUS(gf_mesh_read(gf_test_path(scratch, "missing.obj"), NULL, &m, &err), GF_ERR_IO);
  CHECK(m == NULL);
}

/* ---- the bad-input corpus ---------------------------------------------- */

static gf_status status_named(const char *s) {
  static const struct {
    const char *name;
    gf_status status;
  } names[] = {{"OK", GF_OK},
               {"FORMAT", GF_ERR_FORMAT},
               {"LIMIT", GF_ERR_LIMIT},
               {"UNSUPPORTED", GF_ERR_UNSUPPORTED}};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (strcmp(s, names[i].name) == 0)
      return names[i].status;
  return GF_ERR_INTERNAL;
}

/* Copies the text between backquotes of a table cell. */
static int cell(const char *from, const char *to, char *out, size_t cap) {
  const char *a = memchr(from, '`', (size_t)(to - from));
  if (!a)
    return 0;
  const char *b = memchr(a + 1, '`', (size_t)(to - a - 1));
  if (!b || (size_t)(b - a - 1) >= cap)
    return 0;
  memcpy(out, a + 1, (size_t)(b - a - 1));
  out[b - a - 1] = 0;
  return 1;
}

/* tests/bad/README.md's table: | `file` | what | `STATUS` | `fragment` | exit |. */
static void test_bad_corpus(void) {
  size_t n;
  char *readme = read_bytes(gf_test_path(GF_TEST_BAD, "README.md"), &n);
  CHECK(readme != NULL);
  if (!readme)
    return;
  int cases = 0;
  for (char *line = readme; line && *line;) {
    char *eol = strchr(line, '\n');
    if (!eol)
      eol = line + strlen(line);
    if (strncmp(line, "| `", 3) == 0) {
      char *bars[6];
      int nb = 0;
      for (char *c = line; c < eol && nb < 6; c++)
        if (*c == '|')
          bars[nb++] = c;
      char file[128], status[32], fragment[256];
      if (nb < 6 || !cell(bars[0], bars[1], file, sizeof file) ||
          !cell(bars[2], bars[3], status, sizeof status) ||
          !cell(bars[3], bars[4], fragment, sizeof fragment)) {
        gf_test_fail(__FILE__, __LINE__, "malformed README row: %.60s", line);
      } else {
        const char *path = gf_test_path(GF_TEST_BAD, file);
        gf_mesh *m = NULL;
        gf_error err = {0};
        gf_status want = status_named(status);
        gf_status got = gf_mesh_read(path, NULL, &m, &err);
        char prefix[4200];
        snprintf(prefix, sizeof prefix, "%s: ", path);
        if (got != want || (got != GF_OK && (strncmp(err.message, prefix, strlen(prefix)) != 0 ||
                                             !contains(err.message, fragment))))
          gf_test_fail(__FILE__, __LINE__, "%s: %s (%s), expected %s with '%s'", file,
                       gf_status_string(got), err.message, status, fragment);
        gf_test_checks++;
        if (got == GF_OK) {
          /* Read, so its defect is for validation to count. */
          gf_mesh_defects d;
          CHECK_OK(gf_mesh_validate(m, &d, &err), &err);
          if (strcmp(fragment, "nonfinite_vertices") == 0)
            CHECK(d.nonfinite_vertices > 0);
          if (strcmp(fragment, "nonmanifold_edges") == 0)
            CHECK(d.nonmanifold_edges > 0);
        }
        gf_mesh_free(m);
        cases++;
      }
    }
    line = *eol ? eol + 1 : eol;
  }
  CHECK(cases >= 30);
  gf_free(readme);
}

/* ---- truncation and corruption ---------------------------------------- */

/* Reads an exact-size copy (so a sanitizer sees any over-read) and checks the
 * result is a mesh with valid indices or a clean, named error. */
static void read_untrusted(const unsigned char *data, size_t n, gf_mesh_format format,
                           const char *what, size_t at) {
  unsigned char *copy = malloc(n ? n : 1);
  if (!copy)
    return;
  memcpy(copy, data, n);
  gf_mesh *m = NULL;
  gf_error err = {0};
  gf_mesh_read_options o = {format, 0, 0, NULL, 0};
  gf_status s = gf_mesh_read_memory(copy, n, "u", &o, &m, &err);
  int fine;
  if (s == GF_OK) {
    fine = m != NULL;
    for (size_t i = 0; fine && i < 3 * m->face_count; i++)
      fine = m->faces[i] < m->vertex_count;
  } else {
    fine = m == NULL && (s == GF_ERR_FORMAT || s == GF_ERR_LIMIT || s == GF_ERR_UNSUPPORTED) &&
           strncmp(err.message, "u: ", 3) == 0 && !strchr(err.message, '\n');
  }
  if (!fine)
    gf_test_fail(__FILE__, __LINE__, "%s at %zu (format %s): %s: %s", what, at,
                 gf_mesh_format_name(format), gf_status_string(s), err.message);
  gf_test_checks++;
  gf_mesh_free(m);
  free(copy);
}

static void fuzz(const unsigned char *data, size_t n, gf_mesh_format format, const char *what) {
  for (size_t len = 0; len <= n; len++) {
    read_untrusted(data, len, format, what, len);
    read_untrusted(data, len, GF_MESH_FORMAT_AUTO, what, len);
  }
  static const unsigned char values[] = {0x00, 0xff, 0x7f, '9', '-', ' ', '\n', '/', '#', 'n'};
  unsigned char *copy = malloc(n);
  if (!copy)
    return;
  for (size_t i = 0; i < n; i++)
    for (size_t k = 0; k < sizeof values; k++) {
      memcpy(copy, data, n);
      if (copy[i] == values[k])
        continue;
      copy[i] = values[k];
      read_untrusted(copy, n, format, what, i);
    }
  free(copy);
}

static void test_untrusted(void) {
  const char *obj = "# small\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
                    "f 1/1/1 2/2/1 3/1/1 4/2/1\nf -1 -2 -3\n";
  fuzz((const unsigned char *)obj, strlen(obj), GF_MESH_FORMAT_OBJ, "OBJ");
  const char *ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                    "property float z\nproperty float u\nproperty float v\nelement face 2\n"
                    "property list uchar int vertex_indices\nend_header\n"
                    "0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n3 0 1 2\n4 0 1 2 3\n";
  fuzz((const unsigned char *)ply, strlen(ply), GF_MESH_FORMAT_PLY, "PLY ascii");
  const char *off = "OFF\n# c\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n4 0 1 2 3 1 1 1\n";
  fuzz((const unsigned char *)off, strlen(off), GF_MESH_FORMAT_OFF, "OFF");
  const char *stl = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                    "vertex 1 1 0\nendloop\nendfacet\nendsolid s\n";
  fuzz((const unsigned char *)stl, strlen(stl), GF_MESH_FORMAT_STL, "STL ascii");

  /* Binary PLY and STL, written by gf. */
  gf_mesh *m = attributed_grid(2, GF_MESH_UV | GF_MESH_NORMAL | GF_MESH_COLOR);
  gf_error err = {0};
  gf_mesh_write_options wo = {GF_MESH_FORMAT_PLY, 1, NULL};
  CHECK_OK(gf_mesh_write(tmp_path("fuzz.ply"), m, &wo, &err), &err);
  gf_mesh_free(m);
  size_t n;
  unsigned char *d = read_bytes(tmp_path("fuzz.ply"), &n);
  if (d)
    fuzz(d, n, GF_MESH_FORMAT_PLY, "PLY binary");
  gf_free(d);
  unsigned char bin[84 + 2 * 50] = {0};
  bin[80] = 2;
  const float tris[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 1, 0},
                             {0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 1, 0}};
  for (int t = 0; t < 2; t++)
    memcpy(bin + 84 + 50 * t, tris[t], 48);
  fuzz(bin, sizeof bin, GF_MESH_FORMAT_STL, "STL binary");
  d = read_bytes(gf_test_path(GF_DRC_DIR, "seam.drc"), &n);
  if (d) {
    /* Draco's own decoder: truncations only (its corruption handling is
     * Draco's; see formats/mesh.md). */
    for (size_t len = 0; len <= n; len++)
      read_untrusted(d, len, GF_MESH_FORMAT_DRACO, "DRC", len);
  }
  gf_free(d);
}

/* ---- Draco ------------------------------------------------------------- */

static void test_draco(void) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  const char *grid = gf_test_path(GF_DRC_DIR, "grid.drc");
  CHECK(gf_test_exists(grid));
  CHECK_OK(gf_mesh_read(grid, NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 25);
    CHECK_INT(m->face_count, 32);
    CHECK(m->uv != NULL);
    size_t off = 0;
    for (size_t v = 0; m->uv && v < m->vertex_count; v++)
      off += m->uv[2 * v] != m->positions[3 * v] || m->uv[2 * v + 1] != m->positions[3 * v + 1];
    CHECK_INT(off, 0);
    CHECK_INT(m->uv_conflicts, 0);
    double area = 0;
    for (size_t f = 0; f < m->face_count; f++) {
      const double *a = m->positions + 3 * m->faces[3 * f],
                   *b = m->positions + 3 * m->faces[3 * f + 1],
                   *c = m->positions + 3 * m->faces[3 * f + 2];
      area += 0.5 * fabs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
    }
    CHECK_NEAR(area, 1.0, 1e-12);
    gf_topology *t = NULL;
    CHECK_OK(gf_mesh_topology(m, &t, &err), &err);
    if (t)
      CHECK(t->component_count == 1 && t->boundary_loops == 1 && t->manifold);
    gf_topology_free(t);
  }
  gf_mesh_free(m);
  CHECK_OK(gf_mesh_read(gf_test_path(GF_DRC_DIR, "seam.drc"), NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 4);
    CHECK_INT(m->face_count, 2);
    CHECK_INT(m->uv_conflicts, 2);
  }
  gf_mesh_free(m);
  CHECK_STATUS(gf_mesh_read(gf_test_path(GF_DRC_DIR, "points.drc"), NULL, &m, &err),
               GF_ERR_UNSUPPORTED);
  CHECK(contains(err.message, "point cloud"));
  gf_mesh_read_options o = {0, 0, 10, NULL, 0};
  CHECK_STATUS(gf_mesh_read(grid, &o, &m, &err), GF_ERR_LIMIT);
}

/* ---- threads: OpenMesh's readers are shared singletons behind one lock -- */

typedef struct reader_job {
  const char *path;
  size_t faces;
  int ok;
} reader_job;

static void *read_repeatedly(void *arg) {
  reader_job *j = arg;
  j->ok = 1;
  for (int i = 0; i < 8; i++) {
    gf_mesh *m = NULL;
    gf_error err = {0};
    if (gf_mesh_read(j->path, NULL, &m, &err) != GF_OK || m->face_count != j->faces)
      j->ok = 0;
    gf_mesh_free(m);
  }
  return NULL;
}

static void test_threads(void) {
  reader_job jobs[4] = {{gf_test_path(GF_TEST_DATA, "dirty-spider.obj"), 1368, 0},
                        {gf_test_path(GF_TEST_DATA, "holes-face-mask.off"), 8288, 0},
                        {tmp_path("rt4-binary.ply"), 128, 0},
                        {tmp_path("rt4-ascii.ply"), 128, 0}};
  pthread_t t[4];
  for (int i = 0; i < 4; i++)
    CHECK(pthread_create(&t[i], NULL, read_repeatedly, &jobs[i]) == 0);
  for (int i = 0; i < 4; i++) {
    pthread_join(t[i], NULL);
    CHECK(jobs[i].ok);
  }
}

int main(void) {
  snprintf(scratch, sizeof scratch, "test_mesh_io.scratch");
  mkdir(scratch, 0755);
  test_names();
  test_sniff();
  test_real_meshes();
  test_obj_details();
  test_ply_details();
  test_off_stl_details();
  test_write();
  test_stdin_and_limits();
  test_bad_corpus();
  test_draco();
  test_threads();
  test_untrusted();
  return gf_test_finish("test_mesh_io");
}
