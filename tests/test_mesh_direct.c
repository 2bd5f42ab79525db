/* The direct OBJ and PLY readers (the scan builds the mesh in one pass)
 * against the reference read they replaced (the same scan handing a
 * canonical input to OpenMesh's readers, then the restore): on every mesh
 * file the repository holds (tests/data, tests/bad, examples/meshes, the
 * fuzz corpus, each also forced to OBJ and PLY as the fuzz target does) and
 * on small cases made here for what OpenMesh does quietly (per-corner uv
 * conflicts, normals and colours handed out by face corners, point clouds,
 * faces repeating a vertex, forward and negative indices, numbers that round
 * differently through double and float, every PLY encoding), the two must
 * give the same status, the same message and bit for bit the same mesh. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "gf/mesh.h"
#include "mesh_scan.h"
#include "test_support.h"

#ifndef GF_SOURCE_DIR
#define GF_SOURCE_DIR "."
#endif

static size_t compared, both_ok;

static int same_array(const void *a, const void *b, size_t bytes) {
  if (!a || !b)
    return a == b;
  return bytes == 0 || memcmp(a, b, bytes) == 0;
}

/* Reads `data` both ways as `format` and checks they agree. */
static void compare(const void *data, size_t size, const char *label, gf_mesh_format format) {
  gf_mesh *d = NULL, *r = NULL;
  gf_error ed = {0}, er = {0};
  size_t max = 1u << 20;
  gf_status sd = mesh_read_scanned(data, size, label, format, max, 0, &d, &ed);
  gf_status sr = mesh_read_scanned(data, size, label, format, max, 1, &r, &er);
  compared++;
  if (sd != sr || (sd && strcmp(ed.message, er.message) != 0)) {
    fprintf(stderr, "%s (format %d): direct %d '%s', reference %d '%s'\n", label, (int)format,
            (int)sd, sd ? ed.message : "", (int)sr, sr ? er.message : "");
    CHECK(0);
  } else if (!sd) {
    both_ok++;
    size_t nv = d->vertex_count;
    int same = nv == r->vertex_count && d->face_count == r->face_count &&
               same_array(d->positions, r->positions, 3 * nv * sizeof(double)) &&
               same_array(d->faces, r->faces, 3 * d->face_count * sizeof(uint32_t)) &&
               same_array(d->uv, r->uv, 2 * nv * sizeof(double)) &&
               same_array(d->normals, r->normals, 3 * nv * sizeof(float)) &&
               same_array(d->colors, r->colors, 3 * nv * sizeof(float)) &&
               d->uv_conflicts == r->uv_conflicts;
    if (!same) {
      fprintf(stderr,
              "%s (format %d): meshes differ: direct %zu v %zu f uv %d n %d c %d conflicts %zu, "
              "reference %zu v %zu f uv %d n %d c %d conflicts %zu\n",
              label, (int)format, d->vertex_count, d->face_count, !!d->uv, !!d->normals,
              !!d->colors, d->uv_conflicts, r->vertex_count, r->face_count, !!r->uv,
              !!r->normals, !!r->colors, r->uv_conflicts);
      CHECK(0);
    }
  }
  gf_mesh_free(d);
  gf_mesh_free(r);
}

static void compare_text(const char *text, gf_mesh_format format, const char *label) {
  compare(text, strlen(text), label, format);
}

static void *slurp(const char *path, size_t *n) {
  struct stat st;
  if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
    return NULL; /* a folder */
  FILE *f = fopen(path, "rb");
  if (!f)
    return NULL;
  fseek(f, 0, SEEK_END);
  long len = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *p = malloc((size_t)len + 1);
  if (p && fread(p, 1, (size_t)len, f) != (size_t)len) {
    free(p);
    p = NULL;
  }
  fclose(f);
  *n = (size_t)len;
  return p;
}

/* Every file of a folder: sniffed (OBJ and PLY files), or as the fuzz
 * target reads them (the first byte picks the format; here OBJ and PLY). */
static size_t compare_folder(const char *dir, int fuzz) {
  DIR *dp = opendir(dir);
  CHECK(dp != NULL);
  if (!dp)
    return 0;
  size_t files = 0;
  struct dirent *e;
  while ((e = readdir(dp))) {
    if (e->d_name[0] == '.')
      continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    size_t n;
    unsigned char *data = slurp(path, &n);
    if (!data)
      continue; /* a folder */
    files++;
    if (fuzz) {
      if (n >= 1) {
        compare(data + 1, n - 1, path, GF_MESH_FORMAT_OBJ);
        compare(data + 1, n - 1, path, GF_MESH_FORMAT_PLY);
      }
    } else {
      gf_mesh_format f = gf_mesh_format_sniff(data, n);
      if (f == GF_MESH_FORMAT_OBJ || f == GF_MESH_FORMAT_PLY)
        compare(data, n, path, f);
    }
    free(data);
  }
  closedir(dp);
  return files;
}

/* Made-up cases for what OpenMesh does quietly. */
static void compare_cases(void) {
  static const char *obj[] = {
      /* per-corner uv: vertex 1 gets two values (one conflict), 2 the same twice */
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0.5 0.5\n"
      "f 1/1 2/2 3/3\nf 2/4 4/2 3/3\n",
      /* normals by corner, the first stays; vertex 4 has none */
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvn 0 1 0\nf 1//1 2//2 3//1\nf 2//1 4 3//2\n",
      /* colours on every v line (raw, not over 255), one vertex unused */
      "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 5 5 5 0.5 0.5 0.5\nf 1 2 3\n",
      /* colours on some lines only: dropped */
      "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0 1\nf 1 2 3\n",
      /* point clouds: normals and colours in order when there are as many */
      "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nvn 0 0 1\nvn 1 0 0\n",
      "v 0 0 0\nv 1 0 0\nvn 0 0 1\n",
      /* a face repeating a vertex (kept as stored, its uv unseen), then one without */
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 1\nf 1/1 2/1 1/1 3/1\nf 2/2 4/2 3/2\n",
      /* only repeating faces: a point cloud to OpenMesh */
      "v 0 0 0 1 1 1\nv 1 0 0 1 1 1\nv 0 1 0 1 1 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1 2 1\n",
      /* forward and negative indices, polygons, comments, mtllib, usemtl */
      "mtllib none.mtl\nf 1/1/1 2/2/1 3/2/1 4/1/1 # a quad\nusemtl x\nv 0 0 0\nv 1 0 0\n"
      "v 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\nf -4 -3 -2\n",
      /* numbers: halfway cases for float (double-rounding), exponents, long tokens */
      "v 1.000000059604644775390625 1.00000005960464477539062500001 -0\n"
      "v 1e-30 3.4028235e38 1e39\nv nan inf -infinity\n"
      "vn 1.00000005960464477539062500001 0.1 1e-45\nvn 0.333333333333333314829616256247 2 3\n"
      "vt 16777217 0.30000000000000004\nvt 1.5e-7 7e22\n"
      "f 1/1/1 2/2/2 3/1/1\n",
      "v 0.1 0.2 0.3\nv 123456.789 -0.000001 1e22\nv 9007199254740993 1.7976931348623157e308 "
      "2.2250738585072014e-308\nf 1 2 3\n",
      /* CR LF lines, tabs, a trailing line without newline */
      "v\t0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvn 0 0 1\r\nf 1//1 2//1 3//1",
  };
  char label[64];
  for (size_t i = 0; i < sizeof obj / sizeof obj[0]; i++) {
    snprintf(label, sizeof label, "obj case %zu", i);
    compare_text(obj[i], GF_MESH_FORMAT_OBJ, label);
  }
  static const char *ply[] = {
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
      "property float u\nproperty float v\nproperty ushort red\nproperty ushort green\n"
      "property ushort blue\nelement face 2\nproperty list uchar int vertex_indices\n"
      "end_header\n"
      "0.1 0 0 1.00000005960464477539062500001 0 1 0.25 0.5 65535 0 32768\n"
      "1 0 0 0 0 1 1 0 1 2 3\n0 1 0 0 0 1 0 1 0 0 0\n1 1 0 nan 0 1 1 1 7 7 7\n"
      "3 0 1 2\n4 1 3 2 0\n",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nproperty float red\nproperty float green\nproperty float blue\n"
      "property float nx\nend_header\n0 0 0 0.5 1.5 -1 0\n1 0 0 0 0 0 0\n0 1 0 1 1 1 0\n",
  };
  for (size_t i = 0; i < sizeof ply / sizeof ply[0]; i++) {
    snprintf(label, sizeof label, "ply case %zu", i);
    compare_text(ply[i], GF_MESH_FORMAT_PLY, label);
  }
  /* Binary PLY in both byte orders with extra elements and properties. */
  for (int big = 0; big < 2; big++) {
    unsigned char buf[1024];
    int hn = snprintf((char *)buf, sizeof buf,
                      "ply\nformat binary_%s_endian 1.0\nelement vertex 3\n"
                      "property float x\nproperty double y\nproperty float z\n"
                      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                      "property int extra\nelement face 1\nproperty uchar flags\n"
                      "property list uchar uint vertex_indices\nelement edge 1\n"
                      "property int a\nend_header\n",
                      big ? "big" : "little");
    size_t n = (size_t)hn;
#define PUT(ptr, len)                                                                              \
  do {                                                                                             \
    unsigned char tmp_[8];                                                                         \
    memcpy(tmp_, ptr, len);                                                                        \
    for (size_t k_ = 0; k_ < (size_t)(len); k_++)                                                  \
      buf[n++] = big ? tmp_[(len)-1 - k_] : tmp_[k_];                                              \
  } while (0)
    for (int v = 0; v < 3; v++) {
      float x = (float)v * 0.1f, z = 1.0f / 3.0f;
      double y = 0.1 * v + 1e-12;
      int32_t extra = -v;
      PUT(&x, 4);
      PUT(&y, 8);
      PUT(&z, 4);
      for (int c = 0; c < 3; c++)
        buf[n++] = (unsigned char)(80 * v + c);
      PUT(&extra, 4);
    }
    buf[n++] = 7;
    buf[n++] = 3;
    for (uint32_t c = 0; c < 3; c++)
      PUT(&c, 4);
    int32_t a = 5;
    PUT(&a, 4);
#undef PUT
    snprintf(label, sizeof label, "binary ply case %d", big);
    compare(buf, n, label, GF_MESH_FORMAT_PLY);
  }
}

/* scan_parse_real's fast paths against strtod and strtof, bit for bit, on
 * random decimals of 1 to 21 digits (what printf's %.17g and %.9g and
 * hand-written files hold) and on halfway cases for float and double. */
static void compare_numbers(void) {
  uint64_t seed = 12345;
  size_t bad = 0;
  char buf[64];
  for (int i = 0; i < 200000; i++) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    uint64_t r = seed >> 11;
    int kind = (int)(r % 4);
    if (kind == 0) {
      double x = (double)(r >> 8) * 0x1p-45 * ((r & 1) ? 1 : -1);
      snprintf(buf, sizeof buf, "%.17g", x);
    } else if (kind == 1) {
      double x = ldexp((double)(r >> 11), (int)(r % 120) - 80);
      snprintf(buf, sizeof buf, "%.*g", 1 + (int)(r % 21), x);
    } else if (kind == 2) {
      float x = (float)((double)(r >> 20) * 0x1p-30);
      snprintf(buf, sizeof buf, "%.9g", x);
    } else {
      /* near a float or double halfway point, 17 to 20 digits */
      double a = (double)(float)((double)(r >> 24) * 0x1p-20);
      double h = a + ldexp(a, -24) * ((r & 2) ? 1 : 0x1p-29);
      snprintf(buf, sizeof buf, "%.*e", 16 + (int)(r % 4), h);
    }
    double d;
    float f;
    int kind_got = scan_parse_real(buf, strlen(buf), &d, &f);
    double wd = strtod(buf, NULL);
    float wf = strtof(buf, NULL);
    if (kind_got != NUM_FINITE || memcmp(&d, &wd, sizeof d) || memcmp(&f, &wf, sizeof f)) {
      if (bad++ < 5)
        fprintf(stderr, "'%s': got %a %a, strtod %a strtof %a\n", buf, d, (double)f, wd,
                (double)wf);
    }
  }
  CHECK_INT(bad, 0);
}

int main(void) {
  compare_numbers();
  compare_cases();
  size_t files = 0;
  files += compare_folder(GF_TEST_DATA, 0);
  files += compare_folder(GF_TEST_BAD, 0);
  files += compare_folder(GF_SOURCE_DIR "/examples/meshes", 0);
  files += compare_folder(GF_SOURCE_DIR "/tests/fuzz/corpus/mesh", 1);
  files += compare_folder(GF_SOURCE_DIR "/tests/fuzz/regressions/mesh", 1);
  /* 92 files, 126 reads compared, 35 meshes equal on 2026-12-18. */
  CHECK(files >= 80);
  CHECK(both_ok >= 30);
  printf("test_mesh_direct: %zu files, %zu reads compared, %zu meshes equal\n", files, compared,
         both_ok);
  return gf_test_finish("test_mesh_direct");
}
