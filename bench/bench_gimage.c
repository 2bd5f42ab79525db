/* Geometry-image resampling: time and error against N, on synthetic
 * parameterized meshes (tests/test_gimage_meshes.h) and, given as
 * arguments, parameterized mesh files (gf-param's output).
 *
 *   bench_gimage [-r REPEAT] [-j THREADS] [-s N,N,...] [--no-synthetic] [MESH...]
 *
 * Prints one CSV line per mesh and N on stdout: the resampling time is the
 * median of REPEAT runs (default 5); the error is measured once. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "gf/gimage.h"
#include "gf/mesh.h"
#include "test_gimage_meshes.h"

static void run(const char *name, const gf_mesh *m, const unsigned *sizes, int nsizes, int repeat,
                int threads) {
  for (int s = 0; s < nsizes; s++) {
    double t[64];
    gf_gimage *g = NULL;
    gf_gimage_report rep;
    gf_error err = {0};
    gf_gimage_options o = {0};
    o.size = sizes[s];
    o.threads = threads;
    for (int r = 0; r < repeat; r++) {
      gf_gimage_free(g);
      g = NULL;
      double t0 = bench_wall();
      if (gf_gimage_build(m, &o, &g, &rep, &err)) {
        fprintf(stderr, "bench_gimage: %s: %s\n", name, err.message);
        return;
      }
      t[r] = bench_wall() - t0;
    }
    double t_median = bench_median(t, repeat);
    gf_gimage_error_options eo = {0};
    eo.threads = threads;
    gf_gimage_error_report st;
    double t0 = bench_wall();
    if (gf_gimage_measure_error(g, m, &eo, &st, &err)) {
      fprintf(stderr, "bench_gimage: %s: %s\n", name, err.message);
      gf_gimage_free(g);
      return;
    }
    double te = bench_wall() - t0;
    printf("%s,%zu,%u,%.6f,%.4f,%.6g,%.6g,%.3f,%.4f,%d\n", name, m->face_count, sizes[s], t_median,
           te, st.hausdorff, st.rms, st.psnr, st.normal_error_deg, rep.seam_aligned);
    fflush(stdout);
    gf_gimage_free(g);
  }
}

int main(int argc, char **argv) {
  int repeat = 5, threads = 0, synthetic = 1;
  unsigned sizes[32] = {33, 65, 129, 257, 513, 1025};
  int nsizes = 6;
  int i = 1;
  for (; i < argc; i++) {
    if (strcmp(argv[i], "-r") == 0 && i + 1 < argc)
      repeat = atoi(argv[++i]);
    else if (strcmp(argv[i], "-j") == 0 && i + 1 < argc)
      threads = atoi(argv[++i]);
    else if (strcmp(argv[i], "--no-synthetic") == 0)
      synthetic = 0;
    else if (strcmp(argv[i], "-s") == 0 && i + 1 < argc) {
      nsizes = 0;
      for (char *p = strtok(argv[++i], ","); p && nsizes < 32; p = strtok(NULL, ","))
        sizes[nsizes++] = (unsigned)atoi(p);
    } else
      break;
  }
  if (repeat < 1)
    repeat = 1;
  if (repeat > 64)
    repeat = 64;
  printf("mesh,faces,size,seconds,error_seconds,hausdorff,rms,psnr,normal_error_deg,watertight_"
         "seam\n");
  if (synthetic) {
    struct {
      const char *name;
      gf_mesh *m;
    } syn[] = {
        {"torus-2k", gimage_synth_torus(31, 0)},
        {"torus-20k", gimage_synth_torus(100, 0)},
        {"torus-100k", gimage_synth_torus(224, 0)},
        {"sphere-100k", gimage_synth_sphere(224)},
    };
    for (size_t k = 0; k < sizeof syn / sizeof *syn; k++) {
      if (syn[k].m)
        run(syn[k].name, syn[k].m, sizes, nsizes, repeat, threads);
      gf_mesh_free(syn[k].m);
    }
  }
  for (; i < argc; i++) {
    gf_mesh *m = NULL;
    gf_error err = {0};
    if (gf_mesh_read(argv[i], NULL, &m, &err)) {
      fprintf(stderr, "bench_gimage: %s\n", err.message);
      continue;
    }
    char name[128];
    bench_name(argv[i], name, sizeof name);
    run(name, m, sizes, nsizes, repeat, threads);
    gf_mesh_free(m);
  }
  return 0;
}
