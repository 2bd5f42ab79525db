/* bench_param: gf-param's time and distortion per mesh and method, and the
 * surface error each method leads to in a geometry image of one size.
 *
 *   bench_param [-r REPEAT] [-n N] [-m METHOD[,METHOD...]] [-a AUGMENT] [--synthetic] MESH...
 *
 * Each (mesh, method) is parameterized REPEAT times; the median wall time and
 * the median CPU time (of this process: the work is single-threaded, so it is
 * the better figure on a loaded machine) are reported, with the median of each
 * step. The output is then resampled into an N x N geometry image by libgf's
 * gf_gimage_build() and measured against the mesh by
 * gf_gimage_measure_error(): two-sided Hausdorff and RMS distances as
 * fractions of the bounding-box diagonal. CSV on stdout. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "gf/gimage.h"
#include "gf/mesh.h"
#include "gf/param.h"
#include "synthetic.h"

static void run(const char *name, const gf_mesh *m, gf_param_method method, int augment, int repeat,
                uint32_t N) {
  enum { STEPS = 7 };
  double *t[STEPS];
  for (int k = 0; k < STEPS; k++)
    t[k] = calloc((size_t)repeat, sizeof(double));
  gf_param_report r;
  gf_mesh *out = NULL;
  gf_error err = {0};
  gf_param_options o;
  memset(&o, 0, sizeof o);
  o.method = method;
  o.augment = augment;
  for (int i = 0; i < repeat; i++) {
    gf_mesh_free(out);
    out = NULL;
    double w0 = bench_wall(), c0 = bench_cpu();
    if (gf_param_build(m, &o, &out, NULL, &r, &err)) {
      printf("%s,%zu,%s,%d,FAILED: %s\n", name, m->face_count, gf_param_method_name(method),
             augment, err.message);
      fflush(stdout);
      for (int k = 0; k < STEPS; k++)
        free(t[k]);
      return;
    }
    t[0][i] = bench_wall() - w0;
    t[1][i] = bench_cpu() - c0;
    t[2][i] = r.seconds_prepare;
    t[3][i] = r.seconds_cut;
    t[4][i] = r.seconds_layout;
    t[5][i] = r.seconds_solve;
    t[6][i] = r.seconds_check;
  }
  double med[STEPS];
  for (int k = 0; k < STEPS; k++)
    med[k] = bench_median(t[k], repeat), free(t[k]);
  double haus = NAN, rms = NAN, psnr = NAN, nerr = NAN;
  int aligned = -1;
  if (N >= 2) {
    gf_gimage_options go;
    memset(&go, 0, sizeof go);
    go.size = N;
    gf_gimage *g = NULL;
    gf_gimage_report gr;
    gf_gimage_error_report st;
    gf_gimage_error_options eo;
    memset(&eo, 0, sizeof eo);
    if (!gf_gimage_build(out, &go, &g, &gr, &err) &&
        !gf_gimage_measure_error(g, m, &eo, &st, &err)) {
      haus = st.hausdorff, rms = st.rms, psnr = st.psnr, nerr = st.normal_error_deg;
      aligned = gr.seam_aligned;
    } else {
      fprintf(stderr, "bench_param: %s: geometry image: %s\n", name, err.message);
    }
    gf_gimage_free(g);
  }
  const gf_param_quality *q = &r.quality;
  printf("%s,%zu,%s,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%d,%ld,%zu,%s,%d,%.5g,%.5g,%.5g,"
         "%.5g,%.5g,%u,%.6g,%.6g,%.3f,%.4f,%d\n",
         name, m->face_count, gf_param_method_name(method), augment, med[0], med[1], med[2], med[3],
         med[4], med[5], med[6], r.cut_length_relative, r.augmentations, r.genus, r.boundary_loops,
         gf_param_method_name(r.method_used), r.fallback, q->qc_mean, q->qc_max, q->area_mean,
         q->stretch_l2, q->stretch_max, N, haus, rms, psnr, nerr, aligned);
  fflush(stdout);
  gf_mesh_free(out);
}

int main(int argc, char **argv) {
  int repeat = 3, augment = 0, synthetic = 0;
  uint32_t N = 257;
  const char *methods = "stretch,conformal";
  int first = 1;
  for (; first < argc && argv[first][0] == '-'; first++) {
    const char *a = argv[first];
    if (!strcmp(a, "-r") && first + 1 < argc)
      repeat = atoi(argv[++first]);
    else if (!strcmp(a, "-n") && first + 1 < argc)
      N = (uint32_t)atoi(argv[++first]);
    else if (!strcmp(a, "-m") && first + 1 < argc)
      methods = argv[++first];
    else if (!strcmp(a, "-a") && first + 1 < argc)
      augment = atoi(argv[++first]);
    else if (!strcmp(a, "--synthetic"))
      synthetic = 1;
    else {
      fprintf(stderr,
              "usage: bench_param [-r REPEAT] [-n N] [-m M,...] [-a AUG] [--synthetic] MESH...\n");
      return 2;
    }
  }
  if (repeat < 1)
    repeat = 1;
  printf("mesh,faces,method,augment,seconds,cpu_seconds,prepare,cut,layout,solve,check,"
         "cut_relative,augmentations,genus,loops,method_used,fallback,qc_mean,qc_max,area_mean,"
         "stretch_l2,stretch_max,N,hausdorff,rms,psnr,normal_deg,seam_aligned\n");
  gf_param_method list[GF_PARAM_METHOD_COUNT];
  int nm = 0;
  char *dup = strdup(methods);
  for (char *tok = strtok(dup, ","); tok && nm < GF_PARAM_METHOD_COUNT; tok = strtok(NULL, ",")) {
    int ok;
    gf_param_method m = gf_param_method_from_name(tok, &ok);
    if (!ok) {
      fprintf(stderr, "bench_param: unknown method %s\n", tok);
      return 2;
    }
    list[nm++] = m;
  }
  free(dup);
  if (synthetic) {
    /* Subdivided synthetic surfaces from 2K to 150K faces: spheres (genus 0)
     * and tori (genus 1). */
    struct {
      const char *name;
      gf_mesh *m;
    } syn[] = {{"sphere-1280", gf_synth_sphere(3)},
               {"sphere-20K", gf_synth_sphere(5)},
               {"sphere-82K", gf_synth_sphere(6)},
               {"torus-2K", gf_synth_torus(2, 0.6, 48, 24)},
               {"torus-20K", gf_synth_torus(2, 0.6, 160, 64)},
               {"torus-100K", gf_synth_torus(2, 0.6, 400, 128)},
               {"torus-150K", gf_synth_torus(2, 0.6, 500, 150)}};
    for (size_t i = 0; i < sizeof syn / sizeof syn[0]; i++) {
      if (!syn[i].m)
        continue;
      for (int k = 0; k < nm; k++)
        run(syn[i].name, syn[i].m, list[k], augment, repeat, N);
      gf_mesh_free(syn[i].m);
    }
  }
  for (int i = first; i < argc; i++) {
    gf_mesh *m = NULL;
    gf_error err = {0};
    if (gf_mesh_read(argv[i], NULL, &m, &err)) {
      fprintf(stderr, "bench_param: %s\n", err.message);
      continue;
    }
    char name[256];
    bench_name(argv[i], name, sizeof name);
    for (int k = 0; k < nm; k++)
      run(name, m, list[k], augment, repeat, N);
    gf_mesh_free(m);
  }
  return 0;
}
