/* bench_mesh: mesh reading speed, MB/s, for the direct OBJ and PLY readers
 * (one pass: the strict scan builds the mesh) beside the reference read they
 * replaced in the same run (the same scan handing a canonical copy to
 * OpenMesh's reader, then the restore: libgf's reader until issue 15).
 *
 *   bench_mesh --make DIR          writes DIR/torus-100k.{obj,ply} (100,000
 *                                  faces; the PLY binary) and DIR/
 *                                  torus-100k-f32.obj (positions rounded to
 *                                  float32: 9 digits, like most OBJ files)
 *   bench_mesh [-r REPEAT] FILE... times each file's read REPEAT times
 *
 * Each read is the whole gf_mesh_read() of the file (its bytes from the page
 * cache, the parse, the mesh); the reference read is gf_read_file() and the
 * reference path. Medians of the CPU time (this process, single-threaded):
 * the steadier figure on a loaded machine. CSV on stdout:
 *   file,bytes,faces,direct_s,direct_MBps,reference_s,reference_MBps,speedup */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_scan.h"
#include "synthetic.h"

static int make(const char *dir) {
  gf_mesh *m = gf_synth_torus(1.0, 0.4, 250, 200);
  if (!m) {
    fprintf(stderr, "bench_mesh: cannot make the torus\n");
    return 1;
  }
  char path[4096];
  gf_error err = {0};
  gf_mesh_write_options o = {0};
  snprintf(path, sizeof path, "%s/torus-100k.obj", dir);
  int bad = gf_mesh_write(path, m, &o, &err) != GF_OK;
  o.binary = 1;
  snprintf(path, sizeof path, "%s/torus-100k.ply", dir);
  bad = bad || gf_mesh_write(path, m, &o, &err) != GF_OK;
  for (size_t i = 0; i < 3 * m->vertex_count; i++)
    m->positions[i] = (float)m->positions[i];
  o.binary = 0;
  snprintf(path, sizeof path, "%s/torus-100k-f32.obj", dir);
  bad = bad || gf_mesh_write(path, m, &o, &err) != GF_OK;
  if (bad)
    fprintf(stderr, "bench_mesh: %s\n", err.message);
  gf_mesh_free(m);
  return bad;
}

/* One read of the file, direct or reference; its CPU seconds, or -1. */
static double read_once(const char *path, int reference, size_t *faces) {
  gf_error err = {0};
  gf_mesh *m = NULL;
  double c0 = bench_cpu();
  gf_status st;
  if (!reference) {
    st = gf_mesh_read(path, NULL, &m, &err);
  } else {
    void *data = NULL;
    size_t size = 0;
    st = gf_read_file(path, 0, &data, &size, &err);
    if (!st)
      st = mesh_read_scanned(data, size, path, gf_mesh_format_sniff(data, size),
                             GF_MESH_MAX_ELEMENTS, 1, &m, &err);
    gf_free(data);
  }
  double c = bench_cpu() - c0;
  if (st) {
    fprintf(stderr, "bench_mesh: %s\n", err.message);
    return -1;
  }
  *faces = m->face_count;
  gf_mesh_free(m);
  return c;
}

int main(int argc, char **argv) {
  int repeat = 9, first = 1;
  if (argc == 3 && strcmp(argv[1], "--make") == 0)
    return make(argv[2]);
  if (argc > 2 && strcmp(argv[1], "-r") == 0) {
    repeat = atoi(argv[2]);
    first = 3;
  }
  if (repeat < 1 || first >= argc) {
    fprintf(stderr, "usage: bench_mesh --make DIR | bench_mesh [-r REPEAT] FILE...\n");
    return 2;
  }
  printf("file,bytes,faces,direct_s,direct_MBps,reference_s,reference_MBps,speedup\n");
  double *t[2] = {calloc((size_t)repeat, sizeof(double)), calloc((size_t)repeat, sizeof(double))};
  int status = 0;
  for (int a = first; a < argc; a++) {
    FILE *f = fopen(argv[a], "rb");
    if (!f) {
      fprintf(stderr, "bench_mesh: cannot open %s\n", argv[a]);
      status = 1;
      continue;
    }
    fseek(f, 0, SEEK_END);
    double bytes = (double)ftell(f);
    fclose(f);
    size_t faces = 0;
    int ok = 1;
    /* Alternated, so that a busy moment of the machine hits both. */
    for (int i = 0; i < repeat && ok; i++)
      for (int k = 0; k < 2 && ok; k++)
        ok = (t[k][i] = read_once(argv[a], k, &faces)) >= 0;
    if (!ok) {
      status = 1;
      continue;
    }
    double d = bench_median(t[0], repeat), r = bench_median(t[1], repeat);
    const char *name = strrchr(argv[a], '/');
    printf("%s,%.0f,%zu,%.4f,%.1f,%.4f,%.1f,%.1f\n", name ? name + 1 : argv[a], bytes,
           faces, d, bytes / 1e6 / d, r, bytes / 1e6 / r, r / d);
    fflush(stdout);
  }
  free(t[0]);
  free(t[1]);
  return status;
}
