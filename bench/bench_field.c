/* bench_field: gf-field's speed (bench/run-field.sh). For each geometry
 * image and n: the build's BVH and tracing seconds (median of -r runs), rays
 * per second, and the time and size of writing the file in RLE (the default)
 * and ZIP; then the brute-force reference (every segment against every
 * triangle) beside the BVH build on a small image, with a bit-for-bit check.
 * CSV on stdout:
 *   mesh,triangles,n,threads,method,entries,traced,culled,bvh_s,trace_s,
 *   compute_s,mrays_s,write_rle_s,rle_mb,write_zip_s,zip_mb,equal,cpu_s
 * cpu_s: the tracing threads' processor time divided by their number, the
 * tracing time idle cores would give when the machine is shared.
 * Usage: bench_field [-r REPEAT] [-j THREADS] [-n 16,24,32] [-s SIZE] [GIMAGE.exr...]
 * Without images: a bumpy sphere and a torus of SIZE x SIZE (default 257). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bench_util.h"
#include "gf/field.h"
#include "gf/gimage.h"
#include "test_field_util.h"

static double file_mb(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 ? (double)st.st_size / 1e6 : 0;
}

static const char *tmp_path(const char *tag) {
  static char buf[2][512];
  static int k;
  k ^= 1;
  const char *dir = getenv("TMPDIR");
  snprintf(buf[k], sizeof buf[k], "%s/bench_field_%d_%s.exr", dir ? dir : "/tmp", (int)getpid(),
           tag);
  return buf[k];
}

static void run(const char *name, const gf_gimage *g, uint32_t n, int repeat, int threads,
                gf_field_method method, int write) {
  gf_field_options o = {0};
  o.n = n;
  o.threads = threads;
  o.method = method;
  o.max_bytes = (size_t)16 << 30;
  double bvh[64], trace[64], rate[64], cpu[64];
  gf_field *f = NULL;
  gf_field_report st = {0};
  if (repeat > 64)
    repeat = 64;
  for (int r = 0; r < repeat; r++) {
    gf_field_free(f);
    f = NULL;
    gf_error err = {0};
    if (gf_field_build(g, &o, &f, &st, &err) != GF_OK) {
      fprintf(stderr, "bench_field: %s, n = %u: %s\n", name, n, err.message);
      return;
    }
    bvh[r] = st.bvh_seconds;
    trace[r] = st.trace_seconds;
    rate[r] = st.traced / st.trace_seconds / 1e6;
    cpu[r] = st.trace_cpu_seconds / st.threads;
  }
  double wr = 0, wz = 0, mr = 0, mz = 0;
  if (write) {
    double t[64];
    for (int r = 0; r < repeat; r++) {
      gf_field_write_options w = {0};
      w.threads = threads;
      w.compression = GF_FIELD_COMPRESSION_RLE;
      gf_error err = {0};
      double t0 = bench_wall();
      if (gf_field_write(tmp_path("rle"), f, &w, &err) != GF_OK)
        fprintf(stderr, "bench_field: %s\n", err.message);
      t[r] = bench_wall() - t0;
    }
    wr = bench_median(t, repeat);
    mr = file_mb(tmp_path("rle"));
    unlink(tmp_path("rle"));
    gf_field_write_options w = {0};
    w.threads = threads;
    w.compression = GF_FIELD_COMPRESSION_ZIP;
    gf_error err = {0};
    double t0 = bench_wall();
    if (gf_field_write(tmp_path("zip"), f, &w, &err) != GF_OK)
      fprintf(stderr, "bench_field: %s\n", err.message);
    wz = bench_wall() - t0;
    mz = file_mb(tmp_path("zip"));
    unlink(tmp_path("zip"));
  }
  double b = bench_median(bvh, repeat), tr = bench_median(trace, repeat);
  printf("%s,%zu,%u,%d,%s,%llu,%llu,%llu,%.4f,%.4f,%.4f,%.3f,%.4f,%.2f,%.4f,%.2f,,%.4f\n", name,
         st.triangles, n, st.threads, method == GF_FIELD_BVH ? "bvh" : "brute",
         (unsigned long long)st.entries, (unsigned long long)st.traced,
         (unsigned long long)st.culled, b, tr, b + tr, bench_median(rate, repeat), wr, mr, wz, mz,
         bench_median(cpu, repeat));
  fflush(stdout);
  gf_field_free(f);
}

/* The reference beside the BVH on a small image: times, and equality. */
static void reference(int threads) {
  gf_gimage *g = fu_sphere(33, 0.2);
  const uint32_t n = 8;
  gf_field_options o = {0};
  o.n = n;
  o.threads = threads;
  gf_field *a = NULL, *b = NULL;
  gf_field_report sa, sb;
  gf_error err = {0};
  if (gf_field_build(g, &o, &a, &sa, &err) != GF_OK)
    return;
  o.method = GF_FIELD_BRUTE_FORCE;
  if (gf_field_build(g, &o, &b, &sb, &err) != GF_OK)
    return;
  int equal = memcmp(a->uv, b->uv, gf_field_table_bytes(n, 0)) == 0;
  const gf_field_report *s[2] = {&sa, &sb};
  for (int k = 0; k < 2; k++)
    printf("sphere-33 (reference),%zu,%u,%d,%s,%llu,%llu,%llu,%.4f,%.4f,%.4f,%.4f,0,0,0,0,%s,"
           "%.4f\n",
           s[k]->triangles, n, s[k]->threads, k ? "brute" : "bvh",
           (unsigned long long)s[k]->entries, (unsigned long long)s[k]->traced,
           (unsigned long long)s[k]->culled, s[k]->bvh_seconds, s[k]->trace_seconds,
           s[k]->bvh_seconds + s[k]->trace_seconds, s[k]->traced / s[k]->trace_seconds / 1e6,
           equal ? "yes" : "NO", s[k]->trace_cpu_seconds / s[k]->threads);
  gf_field_free(a);
  gf_field_free(b);
  gf_gimage_free(g);
}

int main(int argc, char **argv) {
  int repeat = 3, threads = 0, size = 257;
  uint32_t ns[16] = {16, 24, 32};
  int n_count = 3, first = 1;
  for (; first < argc && argv[first][0] == '-'; first += 2) {
    if (first + 1 >= argc)
      break;
    const char *v = argv[first + 1];
    if (strcmp(argv[first], "-r") == 0) {
      repeat = atoi(v);
    } else if (strcmp(argv[first], "-j") == 0) {
      threads = atoi(v);
    } else if (strcmp(argv[first], "-s") == 0) {
      size = atoi(v);
    } else if (strcmp(argv[first], "-n") == 0) {
      n_count = 0;
      for (const char *p = v; *p && n_count < 16;) {
        ns[n_count++] = (uint32_t)strtoul(p, (char **)&p, 10);
        if (*p == ',')
          p++;
      }
    }
  }
  if (repeat < 1)
    repeat = 1;
  printf("mesh,triangles,n,threads,method,entries,traced,culled,bvh_s,trace_s,compute_s,mrays_s,"
         "write_rle_s,rle_mb,write_zip_s,zip_mb,equal,cpu_s\n");
  reference(threads);
  if (first >= argc) {
    gf_gimage *g[2] = {fu_sphere((uint32_t)size, 0.15), fu_torus((uint32_t)size, 1.0, 0.4)};
    const char *names[2] = {"bumpy-sphere", "torus"};
    for (int k = 0; k < 2; k++) {
      char name[64];
      snprintf(name, sizeof name, "%s-%d", names[k], size);
      for (int q = 0; q < n_count; q++)
        run(name, g[k], ns[q], repeat, threads, GF_FIELD_BVH, 1);
      gf_gimage_free(g[k]);
    }
  }
  for (int a = first; a < argc; a++) {
    gf_gimage *g = NULL;
    gf_error err = {0};
    if (gf_gimage_read(argv[a], &g, &err) != GF_OK) {
      fprintf(stderr, "bench_field: %s\n", err.message);
      continue;
    }
    char name[128];
    bench_name(argv[a], name, sizeof name);
    for (int q = 0; q < n_count; q++)
      run(name, g, ns[q], repeat, threads, GF_FIELD_BVH, 1);
    gf_gimage_free(g);
  }
  return 0;
}
