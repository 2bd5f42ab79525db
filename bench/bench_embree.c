/* The Embree anchor of gf-field (bench/table1.sh): Embree 3 in robust mode
 * traces exactly the chords gf-field traces, through exactly its triangles,
 * on the same number of threads, and writes nothing.
 *
 * Chords: the 6 n^2 samples of gf_field_sample_position() on the box of
 * gf_field_box() (the library's own), every ordered pair (i, j) on different
 * faces, from sample i towards sample j with t in [0, 1] (org = p_i,
 * dir = p_j - p_i, tnear 0, tfar 1): the segments gf-field traces, before its
 * culling of those that miss the surface's bounds (Embree culls them itself).
 * Triangles: the geometry image's mesh in gf/gimage.h's order, two per pixel
 * quad, (p00, p10, p11) and (p00, p11, p01).
 *
 * Rows are handed to the threads one at a time (as gf-field does); each
 * thread casts its rows' rays one at a time (rtcIntersect1) or in packets
 * of 8 neighbouring targets (rtcIntersect8); both are timed and the faster
 * is the anchor. Times are the median of REPEAT runs of the tracing alone
 * (the scene build is timed apart), in wall-clock seconds.
 *
 *   bench_embree [-n N] [-j THREADS] [-r REPEAT] GIMAGE.exr...
 * prints one CSV row per image:
 *   mesh,triangles,n,threads,rays,hits,build_s,trace1_s,trace8_s,trace1_cpu_s,trace8_cpu_s,
 *   trace_s,way,trace_cpu_s,trace_cpu_per_thread_s,mrays_s
 * (trace_s: the wall seconds of the way, single or packet8, with the fewer
 * processor seconds trace_cpu_s; per thread: over the thread count, what
 * idle cores would give on a shared machine). */
#include <embree3/rtcore.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "gf/field.h"
#include "gf/gimage.h"

typedef struct job {
  RTCScene scene;
  const float *samples;
  uint32_t n, S;
  int packets;
  atomic_uint next_row;
  atomic_ullong hits;
} job;

static void *worker(void *arg) {
  job *J = arg;
  const uint32_t nn = J->n * J->n, S = J->S;
  struct RTCIntersectContext ctx;
  unsigned long long hits = 0;
  for (;;) {
    const uint32_t i = atomic_fetch_add(&J->next_row, 1u);
    if (i >= S)
      break;
    const float *o = &J->samples[3 * (size_t)i];
    const uint32_t fi = i / nn;
    if (!J->packets) {
      for (uint32_t j = 0; j < S; j++) {
        if (j / nn == fi)
          continue;
        const float *p = &J->samples[3 * (size_t)j];
        struct RTCRayHit rh;
        rh.ray.org_x = o[0];
        rh.ray.org_y = o[1];
        rh.ray.org_z = o[2];
        rh.ray.dir_x = p[0] - o[0];
        rh.ray.dir_y = p[1] - o[1];
        rh.ray.dir_z = p[2] - o[2];
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = 1.0f;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcInitIntersectContext(&ctx);
        rtcIntersect1(J->scene, &ctx, &rh);
        hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      }
    } else {
      /* The other faces' samples in index order, 8 at a time (neighbours
       * in a row of a face: a coherent packet). */
      for (uint32_t j0 = 0; j0 < S; j0 += 8) {
        struct RTCRayHit8 rh __attribute__((aligned(32)));
        int valid[8] __attribute__((aligned(32)));
        int any = 0;
        for (int l = 0; l < 8; l++) {
          const uint32_t j = j0 + (uint32_t)l;
          valid[l] = j < S && j / nn != fi ? -1 : 0;
          const float *p = &J->samples[3 * (size_t)(j < S ? j : 0)];
          rh.ray.org_x[l] = o[0];
          rh.ray.org_y[l] = o[1];
          rh.ray.org_z[l] = o[2];
          rh.ray.dir_x[l] = p[0] - o[0];
          rh.ray.dir_y[l] = p[1] - o[1];
          rh.ray.dir_z[l] = p[2] - o[2];
          rh.ray.tnear[l] = 0.0f;
          rh.ray.tfar[l] = 1.0f;
          rh.ray.time[l] = 0.0f;
          rh.ray.mask[l] = 0xFFFFFFFFu;
          rh.ray.id[l] = 0;
          rh.ray.flags[l] = 0;
          rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
          any |= valid[l];
        }
        if (!any)
          continue;
        rtcInitIntersectContext(&ctx);
        rtcIntersect8(valid, J->scene, &ctx, &rh);
        for (int l = 0; l < 8; l++)
          hits += valid[l] && rh.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID;
      }
    }
  }
  atomic_fetch_add(&J->hits, hits);
  return NULL;
}

/* One timed pass over every chord; returns the wall seconds, and the
 * process's processor seconds in *cpu. */
static double trace_all(job *J, int threads, int packets, unsigned long long *hits, double *cpu) {
  pthread_t th[64];
  atomic_store(&J->next_row, 0u);
  atomic_store(&J->hits, 0ull);
  J->packets = packets;
  const double t0 = bench_wall(), c0 = bench_cpu();
  int started = 0;
  for (int k = 1; k < threads; k++)
    if (pthread_create(&th[started], NULL, worker, J) == 0)
      started++;
  worker(J);
  for (int k = 0; k < started; k++)
    pthread_join(th[k], NULL);
  const double t = bench_wall() - t0;
  *cpu = bench_cpu() - c0;
  *hits = atomic_load(&J->hits);
  return t;
}

static int run_image(const char *path, uint32_t n, int threads, int repeat) {
  gf_error err = {0};
  gf_gimage *img = NULL;
  if (gf_gimage_read(path, &img, &err) != GF_OK) {
    fprintf(stderr, "bench_embree: %s\n", err.message);
    return 1;
  }
  float lo[3], hi[3];
  if (gf_field_box(img, lo, hi, &err) != GF_OK) {
    fprintf(stderr, "bench_embree: %s: %s\n", path, err.message);
    gf_gimage_free(img);
    return 1;
  }
  const uint32_t S = 6 * n * n, N = img->size, m = N - 1;
  float *samples = malloc((size_t)S * 3 * sizeof *samples);
  if (!samples) {
    gf_gimage_free(img);
    return 1;
  }
  for (uint32_t i = 0; i < S; i++)
    gf_field_sample_position(n, lo, hi, i, &samples[3 * (size_t)i]);

  char config[64];
  snprintf(config, sizeof config, "threads=%d", threads);
  RTCDevice dev = rtcNewDevice(config);
  if (!dev) {
    fprintf(stderr, "bench_embree: rtcNewDevice failed\n");
    free(samples);
    gf_gimage_free(img);
    return 1;
  }
  const double b0 = bench_wall();
  RTCScene scene = rtcNewScene(dev);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  float *vb = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                      3 * sizeof(float), (size_t)N * N);
  unsigned *ib = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                         3 * sizeof(unsigned), 2 * (size_t)m * m);
  memcpy(vb, img->positions, (size_t)N * N * 3 * sizeof(float));
  for (uint32_t y = 0; y < m; y++)
    for (uint32_t x = 0; x < m; x++) {
      const unsigned p00 = y * N + x, p10 = p00 + 1, p01 = p00 + N, p11 = p01 + 1;
      unsigned *t = &ib[6 * ((size_t)y * m + x)];
      t[0] = p00, t[1] = p10, t[2] = p11;
      t[3] = p00, t[4] = p11, t[5] = p01;
    }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  const double build = bench_wall() - b0;

  job J;
  J.scene = scene;
  J.samples = samples;
  J.n = n;
  J.S = S;
  atomic_init(&J.next_row, 0u);
  atomic_init(&J.hits, 0ull);
  double *t1 = malloc((size_t)repeat * 4 * sizeof *t1), *t8 = t1 + repeat;
  double *c1 = t8 + repeat, *c8 = c1 + repeat;
  unsigned long long hits1 = 0, hits8 = 0;
  for (int r = 0; r < repeat; r++) {
    t1[r] = trace_all(&J, threads, 0, &hits1, &c1[r]);
    t8[r] = trace_all(&J, threads, 1, &hits8, &c8[r]);
  }
  const double s1 = bench_median(t1, repeat), s8 = bench_median(t8, repeat);
  const double p1 = bench_median(c1, repeat), p8 = bench_median(c8, repeat);
  /* The anchor: the faster way by processor time (the steadier figure on a
   * shared machine), with its wall time. */
  const int use8 = p8 < p1;
  const double best = use8 ? s8 : s1, best_cpu = use8 ? p8 : p1;
  const unsigned long long rays = (unsigned long long)S * (S - n * n);
  if (hits1 != hits8)
    fprintf(stderr, "bench_embree: %s: rtcIntersect1 and rtcIntersect8 disagree (%llu, %llu hits)\n",
            path, hits1, hits8);
  char name[64];
  printf("%s,%zu,%u,%d,%llu,%llu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%.4f,%.4f,%.2f\n",
         bench_name(path, name, sizeof name), 2 * (size_t)m * m, n, threads, rays, hits1, build, s1,
         s8, p1, p8, best, use8 ? "packet8" : "single", best_cpu, best_cpu / threads,
         rays / best / 1e6);
  fflush(stdout);
  free(t1);
  rtcReleaseScene(scene);
  rtcReleaseDevice(dev);
  free(samples);
  gf_gimage_free(img);
  return 0;
}

int main(int argc, char **argv) {
  uint32_t n = GF_FIELD_DEFAULT_N;
  int threads = 2, repeat = 3, rc = 0, header = 1;
  for (int a = 1; a < argc; a++) {
    if (strcmp(argv[a], "-n") == 0 && a + 1 < argc) {
      n = (uint32_t)atoi(argv[++a]);
    } else if (strcmp(argv[a], "-j") == 0 && a + 1 < argc) {
      threads = atoi(argv[++a]);
    } else if (strcmp(argv[a], "-r") == 0 && a + 1 < argc) {
      repeat = atoi(argv[++a]);
    } else if (strcmp(argv[a], "--no-header") == 0) {
      header = 0;
    } else if (argv[a][0] == '-') {
      fprintf(stderr, "usage: bench_embree [-n N] [-j THREADS] [-r REPEAT] [--no-header] "
                      "GIMAGE.exr...\n");
      return 2;
    } else {
      if (header)
        printf("mesh,triangles,n,threads,rays,hits,build_s,trace1_s,trace8_s,trace1_cpu_s,"
               "trace8_cpu_s,trace_s,way,trace_cpu_s,trace_cpu_per_thread_s,mrays_s\n");
      header = 0;
      if (threads < 1 || threads > 64 || repeat < 1 || n < GF_FIELD_MIN_N || n > GF_FIELD_MAX_N) {
        fprintf(stderr, "bench_embree: bad -n, -j or -r\n");
        return 2;
      }
      rc |= run_image(argv[a], n, threads, repeat);
    }
  }
  return rc;
}
