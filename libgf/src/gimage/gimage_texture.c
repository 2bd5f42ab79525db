/* Colors of a geometry image from a texture of the original mesh. The
 * parameterization (gf-param's uv) replaces the mesh's texture coordinates,
 * so the texture is reached through geometry instead: each pixel's surface
 * point is projected onto the original, textured mesh (closest point,
 * gimage_bvh.c), whose uv there address the texture. Being a function of the
 * pixel's position alone, it gives mated seam pixels the same color. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"
#include "gf/parallel.h"
#include "gimage_internal.h"

typedef struct texture_ctx {
  gf_gimage *img;
  const gf_mesh *mesh;
  const gf_gimage_texture *tex;
  gimage_bvh bvh;
} texture_ctx;

static double wrap01(double t) {
  return t - floor(t);
}

static void sample(const gf_gimage_texture *t, double u, double v, float out[3]) {
  /* Texel centres at (i + 0.5) / width; v = 1 is row 0. */
  double x = wrap01(u) * t->width - 0.5, y = (1 - wrap01(v)) * t->height - 0.5;
  double fx = floor(x), fy = floor(y);
  double ax = x - fx, ay = y - fy;
  long x0 = (long)fx, y0 = (long)fy;
  long w = t->width, h = t->height;
  for (int k = 0; k < 3; k++)
    out[k] = 0;
  for (int j = 0; j < 2; j++)
    for (int i = 0; i < 2; i++) {
      long xi = ((x0 + i) % w + w) % w, yj = ((y0 + j) % h + h) % h;
      double wgt = (i ? ax : 1 - ax) * (j ? ay : 1 - ay);
      const float *p = t->rgb + 3 * ((size_t)yj * (size_t)w + (size_t)xi);
      for (int k = 0; k < 3; k++)
        out[k] += (float)(wgt * p[k]);
    }
}

static void texture_row(void *ctx, size_t y, unsigned worker) {
  texture_ctx *c = ctx;
  size_t n = c->img->size;
  /* Each query seeds the next from its answer; a row starts unseeded, so the
   * result does not depend on how rows are shared among threads. */
  gimage_hit hit = {.tri = UINT32_MAX};
  for (size_t x = 0; x < n; x++) {
    size_t i = y * n + x;
    const double *o = c->img->origin; /* the textured mesh is in object coordinates */
    double p[3] = {o[0] + c->img->positions[3 * i], o[1] + c->img->positions[3 * i + 1],
                   o[2] + c->img->positions[3 * i + 2]};
    gimage_bvh_closest(&c->bvh, p, INFINITY, &hit);
    float *dst = c->img->colors + 3 * i;
    if (hit.tri == UINT32_MAX) {
      dst[0] = dst[1] = dst[2] = 0;
      continue;
    }
    const uint32_t *f = c->mesh->faces + 3 * (size_t)hit.tri;
    double u = 0, v = 0;
    for (int k = 0; k < 3; k++) {
      u += hit.bary[k] * c->mesh->uv[2 * (size_t)f[k]];
      v += hit.bary[k] * c->mesh->uv[2 * (size_t)f[k] + 1];
    }
    sample(c->tex, u, v, dst);
  }
}

gf_status gf_gimage_apply_texture(gf_gimage *img, const gf_mesh *mesh, const gf_gimage_texture *tex,
                                  int threads, gf_error *err) {
  if (!img || !mesh || !tex || !tex->rgb || !tex->width || !tex->height)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_gimage_apply_texture: missing argument");
  if (!mesh->uv)
    return gf_error_set(
        err, GF_ERR_INVALID,
        "the textured mesh has no uv (texture coordinates) to look the texture up by");
  if (!mesh->face_count || mesh->face_count >= UINT32_MAX)
    return gf_error_set(err, GF_ERR_INVALID, "the textured mesh has %zu faces", mesh->face_count);
  for (size_t i = 0; i < 3 * mesh->face_count; i++)
    if (mesh->faces[i] >= mesh->vertex_count)
      return gf_error_set(err, GF_ERR_INVALID,
                          "textured mesh: face %zu names a vertex out of range", i / 3);
  for (size_t i = 0; i < 3 * mesh->vertex_count; i++)
    if (!isfinite(mesh->positions[i]) || (i < 2 * mesh->vertex_count && !isfinite(mesh->uv[i])))
      return gf_error_set(err, GF_ERR_INVALID, "textured mesh: NaN or infinite position or uv");
  for (size_t i = 0; i < 3 * (size_t)tex->width * tex->height; i++)
    if (!isfinite(tex->rgb[i]))
      return gf_error_set(err, GF_ERR_INVALID, "texture: NaN or infinite value");
  if (!img->colors) {
    img->colors = calloc(3 * (size_t)img->size * img->size, sizeof(float));
    if (!img->colors)
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory for colors");
  }
  texture_ctx c = {img, mesh, tex, {0}};
  if (gimage_bvh_build(&c.bvh, mesh->positions, mesh->faces, mesh->face_count))
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for the textured mesh's tree");
  gf_parallel_for(gf_parallel_workers(threads), img->size, texture_row, &c);
  gimage_bvh_free(&c.bvh);
  return GF_OK;
}
