/* glTF 2.0 input (formats/mesh.md, "glTF 2.0"): files written by real
 * writers (gltfpack, draco_transcoder: tests/make_gltf.sh) read back with
 * the OBJ's faces, topology and, within quantization, positions; small
 * hand-built files for every accessor type, mode, transform and extension
 * rule; and the malformed cases, each with the JSON path its message names. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <jpeglib.h>
#include <png.h>
#include <zlib.h>

#include "gf/gimage.h"
#include "gf/io.h"
#include "gf/mesh.h"
#include "test_support.h"

#ifndef GF_GLTF_DIR
#define GF_GLTF_DIR "."
#endif

static int contains(const char *s, const char *sub) {
  return strstr(s, sub) != NULL;
}

/* ---- Real writers ----------------------------------------------------- */

typedef struct vsort {
  double x;
  uint32_t i;
} vsort;

static int cmp_vsort(const void *a, const void *b) {
  double x = ((const vsort *)a)->x, y = ((const vsort *)b)->x;
  return x < y ? -1 : x > y;
}

static int cmp_face(const void *a, const void *b) {
  const uint32_t *p = a, *q = b;
  for (int k = 0; k < 3; k++)
    if (p[k] != q[k])
      return p[k] < q[k] ? -1 : 1;
  return 0;
}

/* Faces rotated so the smallest index leads (winding kept), then sorted. */
static void canonical(uint32_t *f, size_t n) {
  for (size_t i = 0; i < n; i++) {
    uint32_t *t = f + 3 * i;
    while (t[0] > t[1] || t[0] > t[2]) {
      uint32_t a = t[0];
      t[0] = t[1];
      t[1] = t[2];
      t[2] = a;
    }
  }
  qsort(f, n, 3 * sizeof *f, cmp_face);
}

/* Reads `file` and compares it with `obj`: every vertex lies within tol of
 * exactly one OBJ vertex, and the faces map onto the OBJ's faces. */
static void compare_with_obj(const char *file, const char *obj, double tol_fraction) {
  const char *path = gf_test_path(GF_GLTF_DIR, file);
  gf_error err = {0};
  gf_mesh *g = NULL, *o = NULL;
  CHECK_OK(gf_mesh_read(path, NULL, &g, &err), &err);
  CHECK_OK(gf_mesh_read(gf_test_path(GF_TEST_DATA, obj), NULL, &o, &err), &err);
  if (!g || !o) {
    gf_mesh_free(g);
    gf_mesh_free(o);
    return;
  }
  CHECK_INT(g->vertex_count, o->vertex_count);
  CHECK_INT(g->face_count, o->face_count);
  gf_topology *tg = NULL, *to = NULL;
  CHECK_OK(gf_mesh_topology(g, &tg, &err), &err);
  CHECK_OK(gf_mesh_topology(o, &to, &err), &err);
  if (tg && to) {
    CHECK_INT(tg->component_count, to->component_count);
    CHECK_INT(tg->euler, to->euler);
    CHECK_INT(tg->genus, to->genus);
    CHECK_INT(tg->boundary_loops, to->boundary_loops);
    CHECK_INT(tg->manifold, to->manifold);
  }
  gf_topology_free(tg);
  gf_topology_free(to);
  double lo[3], hi[3];
  gf_mesh_bounds(o, lo, hi);
  double extent = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
  double tol = tol_fraction * extent;
  size_t n = o->vertex_count;
  vsort *s = malloc(n * sizeof *s);
  uint32_t *map = malloc(g->vertex_count * sizeof *map);
  size_t unmatched = 0, ambiguous = 0;
  double worst = 0;
  for (size_t i = 0; i < n; i++) {
    s[i].x = o->positions[3 * i];
    s[i].i = (uint32_t)i;
  }
  qsort(s, n, sizeof *s, cmp_vsort);
  for (size_t v = 0; v < g->vertex_count; v++) {
    const double *p = g->positions + 3 * v;
    size_t lo_i = 0, hi_i = n;
    while (lo_i < hi_i) {
      size_t mid = (lo_i + hi_i) / 2;
      if (s[mid].x < p[0] - tol)
        lo_i = mid + 1;
      else
        hi_i = mid;
    }
    int found = 0;
    double best = 1e300;
    for (size_t k = lo_i; k < n && s[k].x <= p[0] + tol; k++) {
      const double *q = o->positions + 3 * s[k].i;
      double d = fmax(fabs(p[0] - q[0]), fmax(fabs(p[1] - q[1]), fabs(p[2] - q[2])));
      if (d <= tol) {
        found++;
        if (d < best) {
          best = d;
          map[v] = s[k].i;
        }
      }
    }
    if (!found)
      unmatched++;
    else if (best > worst)
      worst = best;
    if (found > 1)
      ambiguous++;
  }
  CHECK_INT(unmatched, 0);
  /* Quantization can put two close vertices within tol of each other; the
   * nearest is taken, and the face comparison below catches a wrong pick. */
  (void)ambiguous;
  if (!unmatched && g->face_count == o->face_count) {
    uint32_t *fg = malloc(3 * g->face_count * sizeof *fg);
    uint32_t *fo = malloc(3 * o->face_count * sizeof *fo);
    for (size_t i = 0; i < 3 * g->face_count; i++)
      fg[i] = map[g->faces[i]];
    memcpy(fo, o->faces, 3 * o->face_count * sizeof *fo);
    canonical(fg, g->face_count);
    canonical(fo, o->face_count);
    CHECK(memcmp(fg, fo, 3 * o->face_count * sizeof *fo) == 0);
    free(fg);
    free(fo);
  }
  printf("%s: worst position error %.3g of the extent (allowed %.3g)\n", file, worst / extent,
         tol_fraction);
  free(s);
  free(map);
  gf_mesh_free(g);
  gf_mesh_free(o);
}

static void test_real_writers(void) {
  if (!gf_test_exists(gf_test_path(GF_GLTF_DIR, "bob-noq.glb"))) {
    gf_test_skip("no gltfpack/draco_transcoder output in %s", GF_GLTF_DIR);
    return;
  }
  /* Plain float32: the OBJ's decimals rounded to float once. */
  compare_with_obj("bob-noq.glb", "genus-bob.obj", 1e-7);
  /* gltfpack's 14-bit positions: half a step is 1/32766 of the extent
   * (measured worst: about 3e-5). */
  compare_with_obj("bob-q.glb", "genus-bob.obj", 1.0 / 32766 * 1.01);
  compare_with_obj("bob-q.gltf", "genus-bob.obj", 1.0 / 32766 * 1.01);
  compare_with_obj("bob-c.glb", "genus-bob.obj", 1.0 / 32766 * 1.01);
  compare_with_obj("mountain-q.glb", "disk-mountain.obj", 1.0 / 32766 * 1.01);
  /* draco_transcoder's default 11-bit positions: half a step is 1/4094. */
  compare_with_obj("bob-draco.glb", "genus-bob.obj", 1.0 / 4094 * 1.01);
}

/* ---- Hand-built files ------------------------------------------------- */

static const char b64chars[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/* JSON text with every "@" replaced by a base64 data: URI of the blob. */
static char *with_data(const char *json, const void *blob, size_t n) {
  const unsigned char *b = blob;
  size_t enc = (n + 2) / 3 * 4;
  char *uri = malloc(enc + 64);
  size_t w = (size_t)sprintf(uri, "data:application/octet-stream;base64,");
  for (size_t i = 0; i < n; i += 3) {
    uint32_t v = (uint32_t)b[i] << 16 | (i + 1 < n ? (uint32_t)b[i + 1] << 8 : 0) |
                 (i + 2 < n ? b[i + 2] : 0);
    uri[w++] = b64chars[v >> 18 & 63];
    uri[w++] = b64chars[v >> 12 & 63];
    uri[w++] = i + 1 < n ? b64chars[v >> 6 & 63] : '=';
    uri[w++] = i + 2 < n ? b64chars[v & 63] : '=';
  }
  uri[w] = 0;
  char *out = malloc(strlen(json) + 4 * strlen(uri) + 1);
  size_t o = 0;
  for (const char *p = json; *p; p++) {
    if (*p == '@') {
      memcpy(out + o, uri, strlen(uri));
      o += strlen(uri);
    } else {
      out[o++] = *p;
    }
  }
  out[o] = 0;
  free(uri);
  return out;
}

/* A GLB of the JSON and a BIN chunk. */
static unsigned char *make_glb(const char *json, const void *bin, size_t n, size_t *size) {
  size_t jl = (strlen(json) + 3) & ~(size_t)3, bl = (n + 3) & ~(size_t)3;
  size_t total = 12 + 8 + jl + (n ? 8 + bl : 0);
  unsigned char *g = calloc(total, 1);
  uint32_t h[5] = {0x46546C67u, 2, (uint32_t)total, (uint32_t)jl, 0x4E4F534Au};
  memcpy(g, h, 20);
  memset(g + 20, ' ', jl);
  memcpy(g + 20, json, strlen(json));
  if (n) {
    uint32_t c[2] = {(uint32_t)bl, 0x004E4942u};
    memcpy(g + 20 + jl, c, 8);
    memcpy(g + 28 + jl, bin, n);
  }
  *size = total;
  return g;
}

static gf_status read_json(const char *json, const void *blob, size_t n,
                           const gf_mesh_read_options *o, gf_mesh **m, gf_error *err) {
  char *text = with_data(json, blob, n);
  gf_status st = gf_mesh_read_memory(text, strlen(text), "t.gltf", o, m, err);
  free(text);
  return st;
}

/* A unit quad: 4 float positions, 6 ubyte indices (two triangles). */
typedef struct quad_blob {
  float pos[12];
  unsigned char idx[8]; /* 6 used, padded */
} quad_blob;

static const quad_blob quad = {{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, {0, 1, 2, 0, 2, 3, 0, 0}};

#define ASSET "\"asset\":{\"version\":\"2.0\"}"
#define QUAD_BODY                                                                               \
  "\"buffers\":[{\"uri\":\"@\",\"byteLength\":54}],"                                           \
  "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":48,"         \
  "\"byteLength\":6}],"                                                                         \
  "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"    \
  "{\"bufferView\":1,\"componentType\":5121,\"count\":6,\"type\":\"SCALAR\"}]"

static void test_quad(void) {
  gf_error err = {0};
  gf_mesh *m = NULL;
  /* Meshes only, no nodes: each mesh once, as stored. */
  const char *j = "{" ASSET "," QUAD_BODY ",\"meshes\":[{\"primitives\":[{\"attributes\":"
                  "{\"POSITION\":0},\"indices\":1}]}]}";
  CHECK_OK(read_json(j, &quad, 54, NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 4);
    CHECK_INT(m->face_count, 2);
    CHECK(m->positions[3] == 1 && m->positions[7] == 1);
    CHECK_INT(m->faces[3], 0);
    CHECK_INT(m->faces[4], 2);
    CHECK_INT(m->faces[5], 3);
    CHECK(m->uv == NULL && m->normals == NULL);
  }
  gf_mesh_free(m);
  m = NULL;
  /* The same as a GLB, BIN chunk for buffer 0; sniffed. */
  const char *jb = "{" ASSET ",\"buffers\":[{\"byteLength\":54}],"
                   "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,"
                   "\"byteOffset\":48,\"byteLength\":6}],"
                   "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,"
                   "\"type\":\"VEC3\"},{\"bufferView\":1,\"componentType\":5121,\"count\":6,"
                   "\"type\":\"SCALAR\"}],\"meshes\":[{\"primitives\":[{\"attributes\":"
                   "{\"POSITION\":0},\"indices\":1}]}],\"nodes\":[{\"mesh\":0,"
                   "\"translation\":[10,0,0]}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0}";
  size_t n;
  unsigned char *g = make_glb(jb, &quad, 54, &n);
  CHECK_INT(gf_mesh_format_sniff(g, n), GF_MESH_FORMAT_GLTF);
  CHECK_OK(gf_mesh_read_memory(g, n, "t.glb", NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->face_count, 2);
    CHECK(m->positions[0] == 10 && m->positions[3] == 11);
  }
  gf_mesh_free(m);
  m = NULL;
  /* Every truncation of the GLB fails cleanly. */
  size_t failures = 0;
  for (size_t k = 0; k < n; k++) {
    if (gf_mesh_read_memory(g, k, "t.glb", NULL, &m, &err) == GF_OK)
      gf_mesh_free(m);
    else
      failures++;
    m = NULL;
  }
  CHECK_INT(failures, n);
  /* Every single-byte corruption of the JSON is read or refused, no crash. */
  for (size_t k = 20; k < 20 + strlen(jb); k += 3) {
    unsigned char save = g[k];
    g[k] = (unsigned char)(save ^ 0x21);
    if (gf_mesh_read_memory(g, n, "t.glb", NULL, &m, &err) == GF_OK)
      gf_mesh_free(m);
    m = NULL;
    g[k] = save;
  }
  free(g);
}

static void test_types_and_modes(void) {
  gf_error err = {0};
  gf_mesh *m = NULL;
  /* Normalized shorts and bytes, a strip, no indices, TEXCOORD_0 as
   * normalized ubyte, COLOR_0 as normalized ubyte VEC4. */
  struct {
    int16_t pos[12];
    unsigned char uv[8];
    unsigned char col[16];
  } blob = {{0, 0, 0, 32767, 0, 0, 0, 32767, 0, 32767, 32767, 0},
            {0, 0, 255, 0, 0, 255, 255, 255},
            {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255}};
  const char *j =
      "{" ASSET ",\"extensionsUsed\":[\"KHR_mesh_quantization\"],\"extensionsRequired\":"
      "[\"KHR_mesh_quantization\"],\"buffers\":[{\"uri\":\"@\",\"byteLength\":48}],"
      "\"bufferViews\":[{\"buffer\":0,\"byteLength\":24},{\"buffer\":0,\"byteOffset\":24,"
      "\"byteLength\":8},{\"buffer\":0,\"byteOffset\":32,\"byteLength\":16}],"
      "\"accessors\":[{\"bufferView\":0,\"componentType\":5122,\"normalized\":true,\"count\":4,"
      "\"type\":\"VEC3\"},{\"bufferView\":1,\"componentType\":5121,\"normalized\":true,"
      "\"count\":4,\"type\":\"VEC2\"},{\"bufferView\":2,\"componentType\":5121,\"normalized\":"
      "true,\"count\":4,\"type\":\"VEC4\"}],\"meshes\":[{\"primitives\":[{\"mode\":5,"
      "\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1,\"COLOR_0\":2}}]}]}";
  CHECK_OK(read_json(j, &blob, 48, NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 4);
    CHECK_INT(m->face_count, 2);
    CHECK(m->positions[3] == 1.0 && m->positions[10] == 1.0);
    /* Strip: (0,1,2), then (1,3,2) so both face +z. */
    CHECK_INT(m->faces[0], 0);
    CHECK_INT(m->faces[1], 1);
    CHECK_INT(m->faces[2], 2);
    CHECK_INT(m->faces[3], 1);
    CHECK_INT(m->faces[4], 3);
    CHECK_INT(m->faces[5], 2);
    /* glTF's v runs down the image, as gf's own: read as stored. */
    CHECK(m->uv && m->uv[1] == 0.0 && m->uv[2] == 1.0 && m->uv[3] == 0.0 && m->uv[5] == 1.0);
    CHECK(m->colors && m->colors[0] == 1.0f && m->colors[1] == 0.0f && m->colors[4] == 1.0f);
  }
  gf_mesh_free(m);
  m = NULL;
  /* KHR_texture_transform of the base-colour texture (set 0): u' = 0.5 u + 0.25,
   * v' = 2 v + 0.125; applied before anything else. */
  const char *jt =
      "{" ASSET ",\"buffers\":[{\"uri\":\"@\",\"byteLength\":48}],"
      "\"bufferViews\":[{\"buffer\":0,\"byteLength\":24},{\"buffer\":0,\"byteOffset\":24,"
      "\"byteLength\":8}],\"accessors\":[{\"bufferView\":0,\"componentType\":5122,"
      "\"normalized\":true,\"count\":4,\"type\":\"VEC3\"},{\"bufferView\":1,\"componentType\":"
      "5121,\"normalized\":true,\"count\":4,\"type\":\"VEC2\"}],\"textures\":[{}],"
      "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,"
      "\"extensions\":{\"KHR_texture_transform\":{\"offset\":[0.25,0.125],\"scale\":[0.5,2]}}}}}],"
      "\"meshes\":[{\"primitives\":[{\"mode\":5,\"material\":0,\"attributes\":"
      "{\"POSITION\":0,\"TEXCOORD_0\":1}}]}]}";
  CHECK_OK(read_json(jt, &blob, 48, NULL, &m, &err), &err);
  if (m && m->uv) {
    CHECK(m->uv[0] == 0.25 && m->uv[1] == 0.125);
    CHECK(m->uv[2] == 0.75 && m->uv[5] == 2.125);
  }
  gf_mesh_free(m);
  m = NULL;
  /* A fan over the quad: (1,2,0), (2,3,0). */
  const char *jf = "{" ASSET "," QUAD_BODY ",\"meshes\":[{\"primitives\":[{\"mode\":6,"
                   "\"attributes\":{\"POSITION\":0}}]}]}";
  CHECK_OK(read_json(jf, &quad, 54, NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->face_count, 2);
    CHECK_INT(m->faces[0], 1);
    CHECK_INT(m->faces[2], 0);
    CHECK_INT(m->faces[3], 2);
  }
  gf_mesh_free(m);
  m = NULL;
  /* Sparse: an accessor without a bufferView (zeros) with two values set. */
  struct {
    unsigned char idx[4];
    float val[6];
    unsigned char tri[4];
  } sp = {{1, 2, 0, 0}, {1, 0, 0, 0, 1, 0}, {0, 1, 2, 0}};
  const char *js =
      "{" ASSET ",\"buffers\":[{\"uri\":\"@\",\"byteLength\":31}],\"bufferViews\":[{\"buffer\":0,"
      "\"byteLength\":2},{\"buffer\":0,\"byteOffset\":4,\"byteLength\":24},{\"buffer\":0,"
      "\"byteOffset\":28,\"byteLength\":3}],\"accessors\":[{\"componentType\":5126,\"count\":3,"
      "\"type\":\"VEC3\",\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":0,"
      "\"componentType\":5121},\"values\":{\"bufferView\":1}}},{\"bufferView\":2,"
      "\"componentType\":5121,\"count\":3,\"type\":\"SCALAR\"}],\"meshes\":[{\"primitives\":"
      "[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}]}";
  CHECK_OK(read_json(js, &sp, 31, NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 3);
    CHECK(m->positions[0] == 0 && m->positions[3] == 1 && m->positions[7] == 1);
  }
  gf_mesh_free(m);
  m = NULL;
}

static void test_scene(void) {
  gf_error err = {0};
  gf_mesh *m = NULL;
  /* Two meshes; node 0 (mirrored: scale -1 in x) has node 1 as a child
   * with a matrix; the default scene flattens both, windings kept outward. */
  const char *j =
      "{" ASSET "," QUAD_BODY ",\"meshes\":[{\"name\":\"a\",\"primitives\":[{\"attributes\":"
      "{\"POSITION\":0},\"indices\":1}]},{\"name\":\"b\",\"primitives\":[{\"attributes\":"
      "{\"POSITION\":0},\"indices\":1}]}],\"nodes\":[{\"mesh\":0,\"scale\":[-1,1,1],"
      "\"children\":[1]},{\"mesh\":1,\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,5,1]}],"
      "\"scenes\":[{\"nodes\":[0]}]}";
  CHECK_OK(read_json(j, &quad, 54, NULL, &m, &err), &err);
  if (m) {
    CHECK_INT(m->vertex_count, 8);
    CHECK_INT(m->face_count, 4);
    CHECK(m->positions[3] == -1);
    /* mirrored: (0,1,2) becomes (0,2,1), still facing +z after the mirror */
    CHECK_INT(m->faces[1], 2);
    CHECK_INT(m->faces[2], 1);
    /* child: mirrored by its parent, then 5 along z */
    CHECK(m->positions[3 * 4 + 2] == 5 && m->positions[3 * 5] == -1);
  }
  gf_mesh_free(m);
  m = NULL;
  gf_mesh_read_options o = {0};
  o.mesh = "b";
  CHECK_OK(read_json(j, &quad, 54, &o, &m, &err), &err);
  if (m) {
    CHECK_INT(m->face_count, 2);
    CHECK(m->positions[2] == 5);
  }
  gf_mesh_free(m);
  m = NULL;
  o.mesh = "0";
  CHECK_OK(read_json(j, &quad, 54, &o, &m, &err), &err);
  if (m)
    CHECK(m->face_count == 2 && m->positions[2] == 0 && m->positions[3] == -1);
  gf_mesh_free(m);
  m = NULL;
  /* A well-formed --mesh that names no mesh of the file is bad input
   * (GF_ERR_INVALID: exit 1); a value that can be no index or name is the
   * caller's mistake (GF_ERR_ARGUMENT: exit 2). */
  o.mesh = "7";
  CHECK_STATUS(read_json(j, &quad, 54, &o, &m, &err), GF_ERR_INVALID);
  CHECK(contains(err.message, "--mesh 7: the file has 2 meshes"));
  o.mesh = "zz";
  CHECK_STATUS(read_json(j, &quad, 54, &o, &m, &err), GF_ERR_INVALID);
  CHECK(contains(err.message, "--mesh 'zz': no mesh of that name"));
  const char *bad_sel[] = {"", "a\tb", "99999999999999999999999"};
  for (int k = 0; k < 3; k++) {
    o.mesh = bad_sel[k];
    CHECK_STATUS(read_json(j, &quad, 54, &o, &m, &err), GF_ERR_ARGUMENT);
    CHECK(contains(err.message, "--mesh"));
  }
  /* Two instances of one mesh at one place: not merged (merging by
   * position is within one instance). */
  const char *j2 = "{" ASSET "," QUAD_BODY ",\"meshes\":[{\"primitives\":[{\"attributes\":"
                   "{\"POSITION\":0},\"indices\":1}]}],\"nodes\":[{\"mesh\":0},{\"mesh\":0}],"
                   "\"scenes\":[{\"nodes\":[0,1]}]}";
  CHECK_OK(read_json(j2, &quad, 54, NULL, &m, &err), &err);
  if (m)
    CHECK(m->vertex_count == 8 && m->face_count == 4 && m->faces[6] == 4);
  gf_mesh_free(m);
  m = NULL;
  /* A cycle. */
  const char *jc = "{" ASSET "," QUAD_BODY ",\"meshes\":[{\"primitives\":[{\"attributes\":"
                   "{\"POSITION\":0},\"indices\":1}]}],\"nodes\":[{\"mesh\":0,\"children\":[1]},"
                   "{\"children\":[0]}],\"scenes\":[{\"nodes\":[0]}]}";
  CHECK_STATUS(read_json(jc, &quad, 54, NULL, &m, &err), GF_ERR_FORMAT);
  CHECK(contains(err.message, "reached twice"));
}

/* One malformed variant: `json` must fail with `status` and a message
 * holding `fragment`. */
static void expect_fail(const char *json, const void *blob, size_t n, gf_status status,
                        const char *fragment) {
  gf_error err = {0};
  gf_mesh *m = NULL;
  gf_status st = read_json(json, blob, n, NULL, &m, &err);
  gf_test_checks++;
  if (st != status || !contains(err.message, fragment) || !contains(err.message, "t.gltf: "))
    gf_test_fail(__FILE__, __LINE__, "expected %s with '%s', got %s: %s",
                 gf_status_string(status), fragment, gf_status_string(st), err.message);
  gf_mesh_free(m);
}

#define MESH_PART                                                                               \
  ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}]}"

static void test_malformed(void) {
  const char *views_ok = "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,"
                         "\"byteOffset\":48,\"byteLength\":6}]";
  char j[2048];
  /* An accessor past its view. */
  snprintf(j, sizeof j, "{" ASSET ",\"buffers\":[{\"uri\":\"@\",\"byteLength\":54}],%s,"
           "\"accessors\":[{\"bufferView\":0,\"byteOffset\":4,\"componentType\":5126,\"count\":4,"
           "\"type\":\"VEC3\"},{\"bufferView\":1,\"componentType\":5121,\"count\":6,\"type\":"
           "\"SCALAR\"}]" MESH_PART, views_ok);
  expect_fail(j, &quad, 54, GF_ERR_FORMAT, "accessors[0]: 4 elements");
  /* A view past its buffer. */
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"@\",\"byteLength\":54}],\"bufferViews\":"
              "[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":50,\"byteLength\":"
              "6}],\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":"
              "\"VEC3\"},{\"bufferView\":1,\"componentType\":5121,\"count\":6,\"type\":"
              "\"SCALAR\"}]" MESH_PART,
              &quad, 54, GF_ERR_FORMAT, "bufferViews[1]: bytes 50 to 56");
  /* A short data: URI. */
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"@\",\"byteLength\":80}]}", &quad, 54,
              GF_ERR_FORMAT, "buffers[0]: the data: URI holds 54 bytes");
  /* An index out of range. */
  quad_blob q = quad;
  q.idx[4] = 9;
  expect_fail("{" ASSET "," QUAD_BODY MESH_PART, &q, 54, GF_ERR_FORMAT,
              "meshes[0].primitives[0].indices: element 4 is 9");
  /* A NaN position. */
  q = quad;
  q.pos[4] = NAN;
  expect_fail("{" ASSET "," QUAD_BODY MESH_PART, &q, 54, GF_ERR_FORMAT,
              "accessors[0]: element 1 component 1 is not finite");
  /* An absurd count on an accessor without data. */
  expect_fail("{" ASSET "," QUAD_BODY ",\"meshes\":[{\"primitives\":[{\"attributes\":"
              "{\"POSITION\":2}}]}]}",
              &quad, 54, GF_ERR_FORMAT, "accessors[2] does not exist");
  char big[1024];
  snprintf(big, sizeof big, "{" ASSET ",\"accessors\":[{\"componentType\":5126,\"count\":"
           "3000000000,\"type\":\"VEC3\"}],\"meshes\":[{\"primitives\":[{\"attributes\":"
           "{\"POSITION\":0}}]}]}");
  expect_fail(big, "", 0, GF_ERR_LIMIT, "accessors[0].count: 3000000000");
  /* Zeros without a bufferView: bounded by the file's size, not only by
   * the element limit (10^7 VEC3 from a 200-byte file). */
  expect_fail("{" ASSET ",\"accessors\":[{\"componentType\":5126,\"count\":10000000,"
              "\"type\":\"VEC3\"}],\"meshes\":[{\"primitives\":[{\"attributes\":"
              "{\"POSITION\":0}}]}]}",
              "", 0, GF_ERR_LIMIT, "10000000 elements without a bufferView exceed the limit");
  /* Lines. */
  expect_fail("{" ASSET "," QUAD_BODY ",\"meshes\":[{\"primitives\":[{\"mode\":1,"
              "\"attributes\":{\"POSITION\":0},\"indices\":1}]}]}",
              &quad, 54, GF_ERR_UNSUPPORTED, "meshes[0].primitives[0].mode: 1 (lines)");
  /* URIs that leave the folder or name a scheme; from memory, every file. */
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"/etc/passwd\",\"byteLength\":4}]}", "", 0,
              GF_ERR_UNSUPPORTED, "buffers[0].uri: '/etc/passwd' is an absolute path");
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"a/../../x.bin\",\"byteLength\":4}]}", "", 0,
              GF_ERR_UNSUPPORTED, "leaves the glTF's folder");
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"%2e%2e/x.bin\",\"byteLength\":4}]}", "", 0,
              GF_ERR_UNSUPPORTED, "leaves the glTF's folder");
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"https://example.com/x.bin\","
              "\"byteLength\":4}]}", "", 0, GF_ERR_UNSUPPORTED, "has a URI scheme");
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"file:///etc/passwd\",\"byteLength\":4}]}", "",
              0, GF_ERR_UNSUPPORTED, "has a URI scheme");
  expect_fail("{" ASSET ",\"buffers\":[{\"uri\":\"x.bin\",\"byteLength\":4}]}", "", 0,
              GF_ERR_UNSUPPORTED, "read only when the glTF is read from a file");
  /* A required extension gf does not read. */
  expect_fail("{" ASSET ",\"extensionsRequired\":[\"EXT_mesh_gpu_instancing\"]," QUAD_BODY
              MESH_PART, &quad, 54, GF_ERR_UNSUPPORTED,
              "extensionsRequired[0]: 'EXT_mesh_gpu_instancing'");
  /* A buffer without data read through a view. */
  expect_fail("{" ASSET ",\"buffers\":[{\"byteLength\":54}],\"bufferViews\":[{\"buffer\":0,"
              "\"byteLength\":48}],\"accessors\":[{\"bufferView\":0,\"componentType\":5126,"
              "\"count\":4,\"type\":\"VEC3\"}],\"meshes\":[{\"primitives\":[{\"attributes\":"
              "{\"POSITION\":0}}]}]}",
              "", 0, GF_ERR_FORMAT, "buffers[0], which has no data");
  /* Not a multiple of three. */
  expect_fail("{" ASSET "," QUAD_BODY ",\"meshes\":[{\"primitives\":[{\"attributes\":"
              "{\"POSITION\":0}}]}]}",
              &quad, 54, GF_ERR_FORMAT, "4 vertices is not a multiple of 3");
  /* Deep nesting and bad JSON. */
  char deep[400];
  strcpy(deep, "{" ASSET ",\"x\":");
  for (int i = 0; i < 100; i++)
    strcat(deep, "[");
  expect_fail(deep, "", 0, GF_ERR_FORMAT, "nested more than 64 deep");
  expect_fail("{" ASSET ",\"buffers\":[{\"byteLength\":4,}]}", "", 0, GF_ERR_FORMAT,
              "JSON byte");
}

/* External files: inside the folder read; a symbolic link out refused. */
static void test_files(void) {
  const char *dir = "test_gltf.scratch";
  mkdir(dir, 0755);
  char path[256];
  snprintf(path, sizeof path, "%s/q.bin", dir);
  FILE *fp = fopen(path, "wb");
  if (!fp) {
    CHECK(0);
    return;
  }
  fwrite(&quad, 1, 54, fp);
  fclose(fp);
  const char *j = "{" ASSET ",\"buffers\":[{\"uri\":\"./sub/../q%2Ebin\",\"byteLength\":54}],"
                  "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,"
                  "\"byteOffset\":48,\"byteLength\":6}],\"accessors\":[{\"bufferView\":0,"
                  "\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},{\"bufferView\":1,"
                  "\"componentType\":5121,\"count\":6,\"type\":\"SCALAR\"}]" MESH_PART;
  snprintf(path, sizeof path, "%s/sub", dir);
  mkdir(path, 0755);
  snprintf(path, sizeof path, "%s/q.gltf", dir);
  fp = fopen(path, "wb");
  fputs(j, fp);
  fclose(fp);
  gf_error err = {0};
  gf_mesh *m = NULL;
  CHECK_OK(gf_mesh_read(path, NULL, &m, &err), &err);
  if (m)
    CHECK_INT(m->face_count, 2);
  gf_mesh_free(m);
  m = NULL;
  /* A link inside the folder that leads out of it. */
  snprintf(path, sizeof path, "%s/out.bin", dir);
  unlink(path);
  CHECK(symlink("/etc/hostname", path) == 0);
  snprintf(path, sizeof path, "%s/l.gltf", dir);
  fp = fopen(path, "wb");
  fputs("{" ASSET ",\"buffers\":[{\"uri\":\"out.bin\",\"byteLength\":1}]}", fp);
  fclose(fp);
  CHECK_STATUS(gf_mesh_read(path, NULL, &m, &err), GF_ERR_UNSUPPORTED);
  CHECK(contains(err.message, "buffers[0].uri: 'out.bin' leads out of the glTF's folder"));
  /* A missing file, and one shorter than byteLength. */
  fp = fopen(path, "wb");
  fputs("{" ASSET ",\"buffers\":[{\"uri\":\"none.bin\",\"byteLength\":1}]}", fp);
  fclose(fp);
  CHECK_STATUS(gf_mesh_read(path, NULL, &m, &err), GF_ERR_IO);
  CHECK(contains(err.message, "buffers[0].uri: cannot open"));
  fp = fopen(path, "wb");
  fputs("{" ASSET ",\"buffers\":[{\"uri\":\"q.bin\",\"byteLength\":99}]}", fp);
  fclose(fp);
  CHECK_STATUS(gf_mesh_read(path, NULL, &m, &err), GF_ERR_FORMAT);
  CHECK(contains(err.message, "buffers[0]: 'q.bin' holds 54 bytes, byteLength says 99"));
}

/* gf's own .glb: a quad split along its diagonal's uv seam (vertex 4
 * repeats vertex 0's position with another uv). Read back as stored with
 * gltf_keep_vertices, merged by position by default. */
static void test_write(void) {
  gf_error err = {0};
  gf_mesh *m = NULL, *back = NULL;
  CHECK_OK(gf_mesh_create(5, 2, GF_MESH_UV | GF_MESH_NORMAL, &m, &err), &err);
  if (!m)
    return;
  const double p[15] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 0};
  const double uv[10] = {0, 0, 1, 0, 1, 1, 0, 1, 0.5, 0.5};
  const uint32_t f[6] = {0, 1, 2, 4, 2, 3};
  memcpy(m->positions, p, sizeof p);
  memcpy(m->uv, uv, sizeof uv);
  memcpy(m->faces, f, sizeof f);
  for (int v = 0; v < 5; v++)
    m->normals[3 * v + 2] = 1;
  mkdir("test_gltf.scratch", 0755);
  const char *path = "test_gltf.scratch/w.glb";
  gf_mesh_write_options wo = {0};
  wo.comment = "a \"quoted\"\tcomment";
  CHECK_OK(gf_mesh_write(path, m, &wo, &err), &err);
  gf_mesh_read_options ro = {0};
  ro.gltf_keep_vertices = 1;
  CHECK_OK(gf_mesh_read(path, &ro, &back, &err), &err);
  if (back) {
    CHECK_INT(back->vertex_count, 5);
    CHECK_INT(back->face_count, 2);
    CHECK(memcmp(back->positions, p, sizeof p) == 0);
    CHECK(memcmp(back->uv, uv, sizeof uv) == 0);
    CHECK(memcmp(back->faces, f, sizeof f) == 0);
    CHECK(back->normals && back->normals[14] == 1.0f);
  }
  gf_mesh_free(back);
  back = NULL;
  CHECK_OK(gf_mesh_read(path, NULL, &back, &err), &err);
  if (back) {
    CHECK_INT(back->vertex_count, 4);
    CHECK_INT(back->faces[3], 0);
    CHECK_INT(back->uv_conflicts, 1);
  }
  gf_mesh_free(back);
  /* Only binary glTF is written; non-finite positions are refused. */
  CHECK_STATUS(gf_mesh_write("test_gltf.scratch/w.gltf", m, &wo, &err), GF_ERR_UNSUPPORTED);
  m->positions[0] = NAN;
  CHECK_STATUS(gf_mesh_write(path, m, NULL, &err), GF_ERR_INVALID);
  gf_mesh_free(m);
}

/* ---- Base-colour textures (gf_mesh_read_base_color) ------------------- */

/* An 8-bit RGB PNG (libpng) or JPEG (libjpeg, quality 95) in memory. */
static unsigned char *png_of(uint32_t w, uint32_t h, const unsigned char *rgb, size_t *n) {
  png_image im;
  memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  im.width = w, im.height = h, im.format = PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&im, NULL, &size, 0, rgb, 0, NULL))
    return NULL;
  unsigned char *p = malloc(size);
  if (p && !png_image_write_to_memory(&im, p, &size, 0, rgb, 0, NULL))
    free(p), p = NULL;
  *n = size;
  return p;
}

static unsigned char *jpeg_of(uint32_t w, uint32_t h, const unsigned char *rgb, size_t *n) {
  struct jpeg_compress_struct c;
  struct jpeg_error_mgr e;
  c.err = jpeg_std_error(&e);
  jpeg_create_compress(&c);
  unsigned char *out = NULL;
  unsigned long size = 0;
  jpeg_mem_dest(&c, &out, &size);
  c.image_width = w, c.image_height = h, c.input_components = 3, c.in_color_space = JCS_RGB;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, 95, TRUE);
  jpeg_start_compress(&c, TRUE);
  while (c.next_scanline < h) {
    JSAMPROW row = (JSAMPROW)(rgb + 3 * (size_t)w * c.next_scanline);
    jpeg_write_scanlines(&c, &row, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  *n = size;
  return out;
}

/* The PNG as gf-gimage's --texture reads it: libpng's linear RGB / 65535. */
static float *png_linear(const unsigned char *p, size_t n, uint32_t *w, uint32_t *h) {
  png_image im;
  memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&im, p, n))
    return NULL;
  im.format = PNG_FORMAT_LINEAR_RGB;
  size_t count = 3 * (size_t)im.width * im.height;
  uint16_t *px = malloc(count * sizeof *px);
  float *f = malloc(count * sizeof *f);
  png_image_finish_read(&im, NULL, px, 0, NULL);
  for (size_t i = 0; i < count; i++)
    f[i] = px[i] / 65535.0f;
  free(px);
  *w = im.width, *h = im.height;
  return f;
}

static void write_bytes(const char *path, const void *p, size_t n) {
  FILE *fp = fopen(path, "wb");
  if (fp) {
    fwrite(p, 1, n, fp);
    fclose(fp);
  }
}

/* A quad whose one primitive uses materials[0]; `extra` are the material,
 * texture and image members, `views` more buffer views after the quad's. */
static char *textured_json(const char *buffer, const char *views, const char *extra) {
  char *j = malloc(4096 + strlen(buffer) + strlen(extra));
  sprintf(j,
          "{" ASSET ",\"buffers\":[%s],\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},"
          "{\"buffer\":0,\"byteOffset\":48,\"byteLength\":6}%s],\"accessors\":[{\"bufferView\":0,"
          "\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},{\"bufferView\":1,"
          "\"componentType\":5121,\"count\":6,\"type\":\"SCALAR\"}],\"meshes\":[{\"primitives\":"
          "[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]}],%s}",
          buffer, views, extra);
  return j;
}

#define TEX_MATERIAL                                                                             \
  "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0},"                \
  "\"baseColorFactor\":[0.5,1,0.25,1]}}],\"textures\":[{\"source\":0}]"

/* A .glb whose images[0] is `img` in a buffer view after the quad. */
static gf_status glb_texture(const char *path, const char *extra, const void *img, size_t n,
                             gf_mesh_texture **t, gf_error *err) {
  unsigned char *bin = calloc(56 + n, 1);
  memcpy(bin, &quad, 54);
  memcpy(bin + 56, img, n);
  char buf[64], view[96];
  snprintf(buf, sizeof buf, "{\"byteLength\":%zu}", 56 + n);
  snprintf(view, sizeof view, ",{\"buffer\":0,\"byteOffset\":56,\"byteLength\":%zu}", n);
  char *j = textured_json(buf, view, extra);
  size_t size = 0;
  unsigned char *g = make_glb(j, bin, 56 + n, &size);
  write_bytes(path, g, size);
  free(g), free(j), free(bin);
  return gf_mesh_read_base_color(path, NULL, t, err);
}

/* A .gltf (quad from a data: URI) with the given members. */
static gf_status gltf_texture(const char *path, const char *extra, gf_mesh_texture **t,
                              gf_error *err) {
  char *j = textured_json("{\"uri\":\"@\",\"byteLength\":54}", "", extra);
  char *text = with_data(j, &quad, 54);
  write_bytes(path, text, strlen(text));
  free(text), free(j);
  return gf_mesh_read_base_color(path, NULL, t, err);
}

/* The texture equals the image decoded as --texture decodes a PNG, rows
 * bottom first, times the factor's RGB. */
static void check_texture(const gf_mesh_texture *t, const float *lin, uint32_t w, uint32_t h,
                          const double f[3], float tol) {
  CHECK(t && t->width == w && t->height == h);
  if (!t || t->width != w || t->height != h)
    return;
  float worst = 0;
  for (uint32_t y = 0; y < h; y++)
    for (uint32_t i = 0; i < 3 * w; i++) {
      float want = (float)(lin[3 * w * (h - 1 - y) + i] * f[i % 3]);
      float d = fabsf(t->rgb[3 * w * y + i] - want);
      worst = d > worst ? d : worst;
    }
  CHECK(worst <= tol);
  if (worst > tol)
    fprintf(stderr, "  texture off by %g (allowed %g)\n", worst, tol);
}

static void test_base_color(void) {
  gf_error err = {0};
  gf_mesh_texture *t = NULL;
  const uint32_t w = 5, h = 3;
  unsigned char rgb[3 * 5 * 3];
  for (size_t i = 0; i < sizeof rgb; i++)
    rgb[i] = (unsigned char)(37 * i + 11);
  /* JPEG gets a flat picture (its loss is in the detail). */
  unsigned char flat[3 * 5 * 3];
  for (size_t i = 0; i < sizeof flat; i++)
    flat[i] = (unsigned char)(i % 3 == 0 ? 200 : i % 3 == 1 ? 100 : 50);
  size_t pn = 0, jn = 0, fn = 0;
  unsigned char *png = png_of(w, h, rgb, &pn), *jpg = jpeg_of(w, h, flat, &jn);
  unsigned char *flat_png = png_of(w, h, flat, &fn);
  CHECK(png && jpg && flat_png);
  if (!png || !jpg || !flat_png)
    return;
  uint32_t lw, lh;
  float *lin = png_linear(png, pn, &lw, &lh);
  const double f[3] = {0.5, 1, 0.25}, one[3] = {1, 1, 1};
  const char *dir = "test_gltf.scratch";
  mkdir(dir, 0755);
  /* In a buffer view of a .glb. */
  CHECK_OK(glb_texture("test_gltf.scratch/t.glb", TEX_MATERIAL ",\"images\":[{\"bufferView\":2,"
                       "\"mimeType\":\"image/png\"}]", png, pn, &t, &err), &err);
  check_texture(t, lin, w, h, f, 0);
  CHECK(t && strcmp(t->source, "images[0]") == 0);
  gf_mesh_texture_free(t);
  /* A file beside a .gltf, and a data: URI. */
  write_bytes("test_gltf.scratch/t.png", png, pn);
  CHECK_OK(gltf_texture("test_gltf.scratch/f.gltf", TEX_MATERIAL ",\"images\":[{\"uri\":"
                        "\"t.png\"}]", &t, &err), &err);
  check_texture(t, lin, w, h, f, 0);
  gf_mesh_texture_free(t);
  char *member = with_data(TEX_MATERIAL ",\"images\":[{\"uri\":\"@\"}]", png, pn);
  CHECK_OK(gltf_texture("test_gltf.scratch/d.gltf", member, &t, &err), &err);
  check_texture(t, lin, w, h, f, 0);
  gf_mesh_texture_free(t);
  free(member);
  /* JPEG: the same curve as libpng's; a flat picture at quality 95 comes
   * back within 0.01 in linear (measured 0.0067: YCbCr rounding, under two
   * 8-bit steps at 200). */
  float *flat_lin = png_linear(flat_png, fn, &lw, &lh);
  const char *no_factor = "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":"
                          "{\"index\":0}}}],\"textures\":[{\"source\":0}],\"images\":"
                          "[{\"bufferView\":2,\"mimeType\":\"image/jpeg\"}]";
  CHECK_OK(glb_texture("test_gltf.scratch/j.glb", no_factor, jpg, jn, &t, &err), &err);
  check_texture(t, flat_lin, w, h, one, 0.01f);
  gf_mesh_texture_free(t);
  t = NULL;

  /* Refused, each with the file and the JSON path. */
  struct {
    const char *extra;
    const void *img;
    size_t n;
    gf_status st;
    const char *msg;
  } bad[] = {
      {no_factor, png, 40, GF_ERR_FORMAT, "t.glb: images[0]: bad PNG"},
      {no_factor, jpg, jn / 2, GF_ERR_FORMAT, "t.glb: images[0]: bad JPEG"},
      {no_factor, "GIF89a......", 12, GF_ERR_UNSUPPORTED, "images[0]: not a PNG or JPEG image"},
      {"\"materials\":[{}]", png, pn, GF_ERR_INVALID, "no primitive read has a base-colour"},
      {"\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0,"
       "\"texCoord\":1}}}],\"textures\":[{\"source\":0}],\"images\":[{\"bufferView\":2}]",
       png, pn, GF_ERR_UNSUPPORTED, "materials[0].pbrMetallicRoughness.baseColorTexture.texCoord: 1"},
      {"\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}],"
       "\"textures\":[{}],\"images\":[{\"bufferView\":2}]",
       png, pn, GF_ERR_UNSUPPORTED, "textures[0]: no source image"},
      {"\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}],"
       "\"textures\":[{\"source\":3}],\"images\":[{\"bufferView\":2}]",
       png, pn, GF_ERR_FORMAT, "textures[0].source: 3 names no image (1)"},
      {"\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":4}}}],"
       "\"textures\":[{\"source\":0}],\"images\":[{\"bufferView\":2}]",
       png, pn, GF_ERR_FORMAT, "baseColorTexture.index: 4 names no texture (1)"},
      {TEX_MATERIAL ",\"images\":[{\"bufferView\":2,\"uri\":\"t.png\"}]", png, pn, GF_ERR_FORMAT,
       "images[0]: needs either a uri or a bufferView"},
      {TEX_MATERIAL ",\"images\":[{\"bufferView\":7}]", png, pn, GF_ERR_FORMAT,
       "images[0].bufferView: 7 names no buffer view (3)"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    CHECK_STATUS(glb_texture("test_gltf.scratch/t.glb", bad[k].extra, bad[k].img, bad[k].n, &t,
                             &err), bad[k].st);
    CHECK(t == NULL);
    CHECK(contains(err.message, bad[k].msg));
    if (!contains(err.message, bad[k].msg))
      fprintf(stderr, "  case %zu: %s\n", k, err.message);
  }
  /* Absurd dimensions: a PNG header of 20000 x 20000 pixels, an empty IDAT. */
  unsigned char big[45] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13,
                           'I', 'H', 'D', 'R', 0, 0, 0x4e, 0x20, 0, 0, 0x4e, 0x20, 8, 2,
                           0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 'I', 'D', 'A', 'T'};
  uint32_t crc = (uint32_t)crc32(0, big + 12, 17), crc2 = (uint32_t)crc32(0, big + 37, 4);
  for (int k = 0; k < 4; k++) {
    big[29 + k] = (unsigned char)(crc >> (24 - 8 * k));
    big[41 + k] = (unsigned char)(crc2 >> (24 - 8 * k));
  }
  CHECK_STATUS(glb_texture("test_gltf.scratch/t.glb", no_factor, big, sizeof big, &t, &err),
               GF_ERR_LIMIT);
  CHECK(contains(err.message, "images[0]: a PNG of 20000 x 20000 pixels (at most 16384 x 16384)"));
  if (!contains(err.message, "20000 x 20000"))
    fprintf(stderr, "  big: %s\n", err.message);
  /* A URI out of the folder, confined as buffers are. */
  CHECK_STATUS(gltf_texture("test_gltf.scratch/o.gltf", TEX_MATERIAL ",\"images\":[{\"uri\":"
                            "\"../t.png\"}]", &t, &err), GF_ERR_UNSUPPORTED);
  CHECK(contains(err.message, "images[0].uri: '../t.png'"));
  /* Two primitives, two textures. */
  char *two = textured_json("{\"uri\":\"@\",\"byteLength\":54}", "",
                            "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorTexture\":"
                            "{\"index\":0}}},{\"pbrMetallicRoughness\":{\"baseColorTexture\":"
                            "{\"index\":1}}}],\"textures\":[{\"source\":0},{\"source\":0}],"
                            "\"images\":[{\"uri\":\"t.png\"}]");
  char *p2 = strstr(two, "\"material\":0}]");
  CHECK(p2 != NULL);
  if (p2) {
    char *t2 = malloc(strlen(two) + 128);
    size_t at = (size_t)(p2 - two) + strlen("\"material\":0}");
    memcpy(t2, two, at);
    strcpy(t2 + at, ",{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":1}");
    strcat(t2, two + at);
    char *text = with_data(t2, &quad, 54);
    write_bytes("test_gltf.scratch/two.gltf", text, strlen(text));
    CHECK_STATUS(gf_mesh_read_base_color("test_gltf.scratch/two.gltf", NULL, &t, &err),
                 GF_ERR_UNSUPPORTED);
    CHECK(contains(err.message, "meshes[0].primitives[1]: another base-colour texture"));
    free(text), free(t2);
  }
  free(two);
  /* Not glTF at all. */
  write_bytes("test_gltf.scratch/q.obj", "v 0 0 0\n", 8);
  CHECK_STATUS(gf_mesh_read_base_color("test_gltf.scratch/q.obj", NULL, &t, &err),
               GF_ERR_UNSUPPORTED);
  CHECK(contains(err.message, "q.obj: not a glTF file"));
  free(lin), free(flat_lin), free(png), free(jpg), free(flat_png);
}

/* gltfpack's textured disk (tests/make_gltf.sh): its base-colour texture is
 * tex.png, and gf-gimage's colors through the .glb equal those through the
 * OBJ with --texture tex.png. */
static void test_base_color_gltfpack(void) {
  const char *obj = gf_test_path(GF_GLTF_DIR, "tex.obj");
  if (!gf_test_exists(obj)) {
    gf_test_skip("no tex.obj (make_gltf fixture)");
    return;
  }
  gf_error err = {0};
  gf_mesh *mo = NULL, *mg = NULL;
  gf_mesh_texture *t = NULL;
  gf_mesh_read_options ro = {0};
  ro.gltf_keep_vertices = 1;
  CHECK_OK(gf_mesh_read(obj, NULL, &mo, &err), &err);
  CHECK_OK(gf_mesh_read(gf_test_path(GF_GLTF_DIR, "tex.glb"), &ro, &mg, &err), &err);
  CHECK_OK(gf_mesh_read_base_color(gf_test_path(GF_GLTF_DIR, "tex.glb"), NULL, &t, &err), &err);
  void *png = NULL;
  size_t pn = 0;
  CHECK_OK(gf_read_file(gf_test_path(GF_GLTF_DIR, "tex.png"), 0, &png, &pn, &err), &err);
  if (!mo || !mg || !t || !png) {
    gf_mesh_free(mo), gf_mesh_free(mg), gf_mesh_texture_free(t), gf_free(png);
    return;
  }
  uint32_t w, h;
  float *lin = png_linear(png, pn, &w, &h);
  const double one[3] = {1, 1, 1};
  check_texture(t, lin, w, h, one, 0);
  gf_mesh_texture *tg = NULL;
  CHECK_OK(gf_mesh_read_base_color(gf_test_path(GF_GLTF_DIR, "tex.gltf"), NULL, &tg, &err), &err);
  check_texture(tg, lin, w, h, one, 0);
  gf_mesh_texture_free(tg);
  /* The disk is its own parameterization: image it, color it both ways. */
  gf_gimage_options go = {0};
  go.size = 17;
  go.threads = 1;
  gf_gimage *a = NULL, *b = NULL;
  CHECK_OK(gf_gimage_build(mo, &go, &a, NULL, &err), &err);
  CHECK_OK(gf_gimage_build(mo, &go, &b, NULL, &err), &err);
  gf_gimage_texture to = {w, h, lin}, tt = {t->width, t->height, t->rgb};
  if (a && b) {
    CHECK_OK(gf_gimage_apply_texture(a, mo, &to, 1, &err), &err);
    CHECK_OK(gf_gimage_apply_texture(b, mg, &tt, 1, &err), &err);
    double worst = 0;
    for (size_t i = 0; a->colors && b->colors && i < 3 * 17 * 17; i++) {
      double d = fabs((double)a->colors[i] - b->colors[i]);
      worst = d > worst ? d : worst;
    }
    /* gltfpack writes v as 1 - v: the texel weights differ in the last
     * bits only (measured 6e-8). */
    CHECK(a->colors && b->colors && worst <= 1e-6);
    if (worst > 1e-6)
      fprintf(stderr, "  colors through the .glb off by %g\n", worst);
  }
  gf_gimage_free(a), gf_gimage_free(b);
  free(lin), gf_free(png);
  gf_mesh_texture_free(t);
  gf_mesh_free(mo), gf_mesh_free(mg);
}

int main(void) {
  test_real_writers();
  test_quad();
  test_types_and_modes();
  test_scene();
  test_malformed();
  test_files();
  test_write();
  test_base_color();
  test_base_color_gltfpack();
  return gf_test_finish("test_gltf");
}
