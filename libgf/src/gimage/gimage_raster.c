/* Resampling a parameterized mesh into a geometry image (Gu, Gortler and
 * Hoppe 2002, section 5): every pixel takes the surface point at its uv.
 *
 * The uv triangles are rasterized rather than searched per pixel: each
 * triangle visits the pixels of its bounding box and scores each by its
 * signed distance (in pixels) to the nearest of the triangle's edges, positive
 * inside. A pixel keeps the triangle it lies deepest inside, ties to the
 * lower face index; pixels a hair outside every triangle (the border, edges
 * rounded from float uv) take the best triangle within a tolerance, their
 * barycentrics clamped. That rule is a function of the mesh alone, so the
 * image does not depend on the order triangles are visited in, nor on the
 * thread count: the image is cut into bands of rows, handed out to the
 * threads, each band with the triangles that overlap it. */
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "gf/gimage.h"
#include "gf/parallel.h"
#include "gimage_internal.h"

#define BAND_ROWS 8
/* How far outside (in pixels) a pixel may be and still take a triangle. */
#define OUTSIDE_TOLERANCE 1e-2
/* How close (in pixels) a vertex's uv must be to a pixel to be snapped. */
#define SNAP_TOLERANCE 1e-9

/* A face as the rasterizer sees it; made on the fly from the uv, since
 * storing it for every face costs more (in memory traffic) than rebuilding
 * it the once or twice a face is visited. */
typedef struct face_setup {
  double x[3], y[3];  /* uv in pixel units */
  double inv_len[3];  /* 1 / length of edge k (from vertex k to k+1) */
  double area2;       /* twice the signed pixel area */
  int x0, x1, y0, y1; /* candidate pixels */
} face_setup;

/* floor and ceil for the pixel range, where libm's would be calls (x86-64
 * without SSE4.1 has no rounding instruction). |x| stays far below INT_MAX. */
static int ifloor(double x) {
  int i = (int)x;
  return i - (x < i);
}

static int iceil(double x) {
  int i = (int)x;
  return i + (x > i);
}

/* What setup_face() found a face to be. */
typedef enum face_kind {
  FACE_COVERS,    /* may cover pixels */
  FACE_NO_PIXELS, /* positive area, but between pixel centres */
  FACE_ZERO_AREA, /* zero uv area */
  FACE_FLIPPED    /* negatively oriented */
} face_kind;

/* Fills s for face f. */
static face_kind setup_face(const gf_mesh *m, size_t f, uint32_t n, face_setup *s) {
  const uint32_t *v = m->faces + 3 * f;
  double scale = (double)(n - 1), lmax = 0;
  for (int k = 0; k < 3; k++) {
    s->x[k] = m->uv[2 * (size_t)v[k]] * scale;
    s->y[k] = m->uv[2 * (size_t)v[k] + 1] * scale;
  }
  for (int k = 0; k < 3; k++) {
    int k1 = (k + 1) % 3;
    double dx = s->x[k1] - s->x[k], dy = s->y[k1] - s->y[k], l2 = dx * dx + dy * dy;
    s->inv_len[k] = l2;
    if (l2 > lmax)
      lmax = l2;
  }
  s->area2 = (s->x[1] - s->x[0]) * (s->y[2] - s->y[0]) - (s->y[1] - s->y[0]) * (s->x[2] - s->x[0]);
  /* Relative to the longest edge: collinear uv rounds to a tiny area of
   * either sign, and is zero, not flipped. */
  if (!(fabs(s->area2) > 1e-12 * lmax))
    return FACE_ZERO_AREA;
  if (s->area2 < 0)
    return FACE_FLIPPED;
  for (int k = 0; k < 3; k++)
    s->inv_len[k] = 1 / sqrt(s->inv_len[k]);
  double xmin = s->x[0], xmax = s->x[0], ymin = s->y[0], ymax = s->y[0];
  for (int k = 1; k < 3; k++) {
    xmin = s->x[k] < xmin ? s->x[k] : xmin;
    xmax = s->x[k] > xmax ? s->x[k] : xmax;
    ymin = s->y[k] < ymin ? s->y[k] : ymin;
    ymax = s->y[k] > ymax ? s->y[k] : ymax;
  }
  s->x0 = iceil(xmin - OUTSIDE_TOLERANCE);
  s->x1 = ifloor(xmax + OUTSIDE_TOLERANCE);
  s->y0 = iceil(ymin - OUTSIDE_TOLERANCE);
  s->y1 = ifloor(ymax + OUTSIDE_TOLERANCE);
  if (s->x0 < 0)
    s->x0 = 0;
  if (s->y0 < 0)
    s->y0 = 0;
  if (s->x1 > (int)n - 1)
    s->x1 = (int)n - 1;
  if (s->y1 > (int)n - 1)
    s->y1 = (int)n - 1;
  return s->x0 <= s->x1 && s->y0 <= s->y1 ? FACE_COVERS : FACE_NO_PIXELS;
}

typedef struct raster_ctx {
  const gf_mesh *mesh;
  gf_gimage *img;
  const float *normals; /* 3 per vertex */
  const uint32_t *band_start, *band_faces;
  size_t band_count;
  uint32_t n;
  /* per band results */
  size_t *outside, *uncovered;
  uint32_t *first_uncovered; /* pixel index, per band */
} raster_ctx;

static double edge_fn(double ax, double ay, double bx, double by, double px, double py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

static void interpolate(const raster_ctx *c, uint32_t f, double px, double py, size_t pixel) {
  const gf_mesh *m = c->mesh;
  const uint32_t *v = m->faces + 3 * (size_t)f;
  double scale = (double)(c->n - 1), fx[3], fy[3], w[3];
  for (int k = 0; k < 3; k++) {
    fx[k] = m->uv[2 * (size_t)v[k]] * scale;
    fy[k] = m->uv[2 * (size_t)v[k] + 1] * scale;
  }
  double area2 = edge_fn(fx[0], fy[0], fx[1], fy[1], fx[2], fy[2]);
  for (int k = 0; k < 3; k++) {
    int a = (k + 1) % 3, b = (k + 2) % 3;
    w[k] = edge_fn(fx[a], fy[a], fx[b], fy[b], px, py) / area2;
  }
  if (w[0] < 0 || w[1] < 0 || w[2] < 0) {
    double s = 0;
    for (int k = 0; k < 3; k++)
      s += (w[k] = w[k] < 0 ? 0 : w[k]);
    for (int k = 0; k < 3; k++)
      w[k] /= s;
  }
  /* Relative to the origin before weighting: the differences are of the
   * object's size, so the sum keeps double precision relative to it however
   * far the object lies from the mesh's zero. */
  float *pos = c->img->positions + 3 * pixel;
  const double *o = c->img->origin;
  for (int k = 0; k < 3; k++) {
    double s = 0;
    for (int i = 0; i < 3; i++)
      s += w[i] * (m->positions[3 * (size_t)v[i] + k] - o[k]);
    pos[k] = (float)s;
  }
  if (c->img->normals) {
    double nv[3], l2 = 0;
    for (int k = 0; k < 3; k++) {
      double s = 0;
      for (int i = 0; i < 3; i++)
        s += w[i] * c->normals[3 * (size_t)v[i] + k];
      nv[k] = s;
      l2 += s * s;
    }
    if (!(l2 > 1e-30)) {
      /* Opposite vertex normals cancel: fall back to the face's own. */
      const double *a = m->positions + 3 * (size_t)v[0], *b = m->positions + 3 * (size_t)v[1],
                   *cc = m->positions + 3 * (size_t)v[2];
      double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      double e2[3] = {cc[0] - a[0], cc[1] - a[1], cc[2] - a[2]};
      nv[0] = e1[1] * e2[2] - e1[2] * e2[1];
      nv[1] = e1[2] * e2[0] - e1[0] * e2[2];
      nv[2] = e1[0] * e2[1] - e1[1] * e2[0];
      l2 = nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2];
      if (!(l2 > 0))
        nv[0] = nv[1] = 0, nv[2] = 1, l2 = 1;
    }
    double il = 1 / sqrt(l2);
    for (int k = 0; k < 3; k++)
      c->img->normals[3 * pixel + k] = (float)(nv[k] * il);
  }
  if (c->img->colors) {
    for (int k = 0; k < 3; k++) {
      double s = 0;
      for (int i = 0; i < 3; i++)
        s += w[i] * m->colors[3 * (size_t)v[i] + k];
      c->img->colors[3 * pixel + k] = (float)s;
    }
  }
}

static void raster_band(void *ctx, size_t band, unsigned worker) {
  raster_ctx *c = ctx;
  uint32_t n = c->n;
  int y0 = (int)(band * BAND_ROWS), y1 = y0 + BAND_ROWS - 1;
  if (y1 > (int)n - 1)
    y1 = (int)n - 1;
  size_t rows = (size_t)(y1 - y0 + 1);
  double *score = malloc(rows * n * sizeof *score);
  uint32_t *best = malloc(rows * n * sizeof *best);
  if (!score || !best) {
    free(score);
    free(best);
    c->uncovered[band] = SIZE_MAX; /* reported as out of memory */
    return;
  }
  for (size_t i = 0; i < rows * n; i++)
    score[i] = -INFINITY, best[i] = UINT32_MAX;
  for (uint32_t j = c->band_start[band]; j < c->band_start[band + 1]; j++) {
    uint32_t f = c->band_faces[j];
    face_setup setup, *fs = &setup;
    face_kind kind = setup_face(c->mesh, f, n, fs);
    assert(kind == FACE_COVERS); /* check_mesh() binned only those */
    (void)kind;
    int ya = fs->y0 > y0 ? fs->y0 : y0, yb = fs->y1 < y1 ? fs->y1 : y1;
    for (int y = ya; y <= yb; y++) {
      double *srow = score + (size_t)(y - y0) * n;
      uint32_t *brow = best + (size_t)(y - y0) * n;
      for (int x = fs->x0; x <= fs->x1; x++) {
        double s = INFINITY;
        for (int k = 0; k < 3; k++) {
          int k1 = (k + 1) % 3;
          double e = edge_fn(fs->x[k], fs->y[k], fs->x[k1], fs->y[k1], x, y) * fs->inv_len[k];
          if (e < s)
            s = e;
        }
        /* Faces come in increasing index: strictly better wins. */
        if (s > srow[x])
          srow[x] = s, brow[x] = f;
      }
    }
  }
  size_t outside = 0, uncovered = 0;
  uint32_t first = UINT32_MAX;
  for (size_t r = 0; r < rows; r++)
    for (uint32_t x = 0; x < n; x++) {
      size_t i = r * n + x, pixel = (size_t)(y0 + (int)r) * n + x;
      if (best[i] == UINT32_MAX || score[i] < -OUTSIDE_TOLERANCE) {
        if (first == UINT32_MAX)
          first = (uint32_t)pixel;
        uncovered++;
        continue;
      }
      if (score[i] < -1e-9)
        outside++;
      interpolate(c, best[i], x, y0 + (double)r, pixel);
    }
  c->outside[band] = outside;
  c->uncovered[band] = uncovered;
  c->first_uncovered[band] = first;
  free(score);
  free(best);
}

/* Vertex normals: the mesh's own, else the area-weighted sum of the face
 * normals around each position (welded bitwise, so that the duplicated
 * vertices of a seam get the same normal on both sides). */
static float *vertex_normals(const gf_mesh *m) {
  size_t nv = m->vertex_count;
  float *out = malloc((3 * nv + 1) * sizeof *out);
  if (!out)
    return NULL;
  int own = m->normals != NULL;
  for (size_t i = 0; own && i < 3 * nv; i++)
    own = isfinite(m->normals[i]);
  if (own) {
    memcpy(out, m->normals, 3 * nv * sizeof *out);
    return out;
  }
  uint32_t *ids = malloc((nv + 1) * sizeof *ids);
  double *acc = calloc(3 * nv + 1, sizeof *acc);
  if (!ids || !acc || gimage_weld(m->positions, nv, 3 * sizeof(double), 3 * sizeof(double), ids)) {
    free(ids);
    free(acc);
    free(out);
    return NULL;
  }
  for (size_t f = 0; f < m->face_count; f++) {
    const uint32_t *v = m->faces + 3 * f;
    const double *a = m->positions + 3 * (size_t)v[0], *b = m->positions + 3 * (size_t)v[1],
                 *c = m->positions + 3 * (size_t)v[2];
    double nrm[3]; /* twice the area times the unit normal: area-weighted */
    gf_tri_cross(a, b, c, nrm);
    for (int i = 0; i < 3; i++)
      for (int k = 0; k < 3; k++)
        acc[3 * (size_t)ids[v[i]] + k] += nrm[k];
  }
  for (size_t i = 0; i < nv; i++) {
    const double *s = acc + 3 * (size_t)ids[i];
    double l = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int k = 0; k < 3; k++)
      out[3 * i + k] = l > 0 ? (float)(s[k] / l) : (k == 2);
  }
  free(ids);
  free(acc);
  return out;
}

/* Checks what the resampling relies on; rows[2f], rows[2f+1] receive the
 * pixel rows face f may cover (first > last: none). */
static gf_status check_mesh(const gf_mesh *m, uint32_t n, int32_t *rows, gf_gimage_report *rep,
                            gf_error *err) {
  size_t nv = m->vertex_count;
  for (size_t f = 0; f < m->face_count; f++)
    for (int k = 0; k < 3; k++)
      if (m->faces[3 * f + k] >= nv)
        return gf_error_set(err, GF_ERR_INVALID,
                            "face %zu names vertex %u, but the mesh has %zu vertices", f,
                            m->faces[3 * f + k], nv);
  size_t bad_pos = 0, bad_uv = 0, bad_color = 0, outside = 0, flipped = 0;
  size_t first_pos = 0, first_uv = 0, first_color = 0, first_out = 0, first_flip = 0;
  /* Only vertices that faces use matter; mark them. */
  unsigned char *used = calloc(nv + 1, 1);
  if (!used)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  for (size_t i = 0; i < 3 * m->face_count; i++)
    used[m->faces[i]] = 1;
  for (size_t i = 0; i < nv; i++) {
    if (!used[i])
      continue;
    const double *p = m->positions + 3 * i, *uv = m->uv + 2 * i;
    if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
      if (!bad_pos++)
        first_pos = i;
    if (m->colors && (!isfinite(m->colors[3 * i]) || !isfinite(m->colors[3 * i + 1]) ||
                      !isfinite(m->colors[3 * i + 2])))
      if (!bad_color++)
        first_color = i;
    if (!isfinite(uv[0]) || !isfinite(uv[1])) {
      if (!bad_uv++)
        first_uv = i;
    } else if (uv[0] < 0 || uv[0] > 1 || uv[1] < 0 || uv[1] > 1) {
      if (!outside++)
        first_out = i;
    }
  }
  free(used);
  if (bad_pos)
    return gf_error_set(err, GF_ERR_INVALID,
                        "%zu vertices have NaN or infinite positions (first: vertex %zu)", bad_pos,
                        first_pos);
  if (bad_uv)
    return gf_error_set(err, GF_ERR_INVALID,
                        "%zu vertices have NaN or infinite uv (first: vertex %zu)", bad_uv,
                        first_uv);
  if (bad_color)
    return gf_error_set(err, GF_ERR_INVALID,
                        "%zu vertices have NaN or infinite colors (first: vertex %zu)", bad_color,
                        first_color);
  if (outside)
    return gf_error_set(err, GF_ERR_INVALID,
                        "%zu vertices have uv outside the unit square [0,1]^2 (first: vertex "
                        "%zu at uv (%.17g, %.17g))",
                        outside, first_out, m->uv[2 * first_out], m->uv[2 * first_out + 1]);
  double scale = (double)(n - 1), area = 0;
  for (size_t f = 0; f < m->face_count; f++) {
    face_setup fs;
    face_kind kind = setup_face(m, f, n, &fs);
    rows[2 * f] = 1, rows[2 * f + 1] = 0; /* covers no row */
    if (kind == FACE_FLIPPED) {
      if (!flipped++)
        first_flip = f;
    } else if (kind == FACE_ZERO_AREA) {
      rep->zero_area_faces++;
    } else {
      area += fs.area2 / (2 * scale * scale);
      if (kind == FACE_COVERS)
        rows[2 * f] = fs.y0, rows[2 * f + 1] = fs.y1;
    }
  }
  if (flipped)
    return gf_error_set(err, GF_ERR_INVALID,
                        "%zu flipped uv triangles (negative signed area; first: face %zu); a "
                        "geometry image needs a one-to-one map",
                        flipped, first_flip);
  rep->uv_area = area;
  if (fabs(area - 1) > 1e-5)
    return gf_error_set(err, GF_ERR_INVALID,
                        "the uv triangles' areas sum to %.9g, not 1: they %s the unit square", area,
                        area > 1 ? "overlap on" : "leave gaps in");
  return GF_OK;
}

gf_status gf_gimage_build(const gf_mesh *mesh, const gf_gimage_options *options,
                          gf_gimage **out, gf_gimage_report *report, gf_error *err) {
  gf_gimage_options opt = {0};
  if (options)
    opt = *options;
  gf_gimage_report rep_local;
  gf_gimage_report *rep = report ? report : &rep_local;
  memset(rep, 0, sizeof *rep);
  *out = NULL;
  uint32_t n = opt.size ? opt.size : GF_GIMAGE_DEFAULT_SIZE;
  if (n < GF_GIMAGE_MIN_SIZE || n > GF_GIMAGE_MAX_SIZE)
    return gf_error_set(err, GF_ERR_LIMIT, "geometry image size %u is out of range [%d, %d]", n,
                        GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE);
  if (!mesh)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_gimage_build: no mesh");
  if (!mesh->uv)
    return gf_error_set(err, GF_ERR_INVALID,
                        "the mesh has no uv: a geometry image needs a parameterization onto the "
                        "unit square (run gf-param first)");
  if (mesh->face_count == 0)
    return gf_error_set(err, GF_ERR_INVALID, "the mesh has no faces");
  if (mesh->face_count >= UINT32_MAX)
    return gf_error_set(err, GF_ERR_LIMIT, "too many faces (%zu)", mesh->face_count);

  gf_status s = GF_OK;
  gf_gimage *img = NULL;
  float *normals = NULL;
  uint32_t *band_start = NULL, *band_faces = NULL, *first_uncovered = NULL;
  size_t *outside = NULL, *uncovered = NULL;
  unsigned char *snapped = NULL, *used = NULL;
  int32_t *fs = malloc(2 * mesh->face_count * sizeof *fs);
  if (!fs) {
    s = gf_error_set(err, GF_ERR_NOMEM, "out of memory for %zu faces", mesh->face_count);
    goto fail;
  }
  if ((s = check_mesh(mesh, n, fs, rep, err)))
    goto fail;
  unsigned attr = 0;
  if (!(opt.omit & GF_MESH_NORMAL))
    attr |= GF_MESH_NORMAL;
  if (!(opt.omit & GF_MESH_COLOR) && mesh->colors)
    attr |= GF_MESH_COLOR;
  if ((s = gf_gimage_create(n, attr, &img, err)))
    goto fail;
  /* The local frame: the centre of the bounding box, (min + max) / 2 in
   * double, which scales exactly with the mesh by any power of two. */
  {
    double lo[3], hi[3];
    gf_mesh_bounds(mesh, lo, hi);
    for (int k = 0; k < 3; k++)
      img->origin[k] = lo[k] <= hi[k] ? 0.5 * lo[k] + 0.5 * hi[k] : 0;
  }
  if (img->normals && !(normals = vertex_normals(mesh))) {
    s = gf_error_set(err, GF_ERR_NOMEM, "out of memory for vertex normals");
    goto fail;
  }

  /* Bin the faces into bands of rows (counting pass, then filling pass, both
   * in face order so each band's list is sorted). */
  size_t bands = (n + BAND_ROWS - 1) / BAND_ROWS;
  band_start = calloc(bands + 2, sizeof *band_start);
  outside = calloc(bands, sizeof *outside);
  uncovered = calloc(bands, sizeof *uncovered);
  first_uncovered = calloc(bands, sizeof *first_uncovered);
  if (band_start && outside && uncovered && first_uncovered) {
    for (size_t f = 0; f < mesh->face_count; f++)
      if (fs[2 * f] <= fs[2 * f + 1])
        for (int b = fs[2 * f] / BAND_ROWS; b <= fs[2 * f + 1] / BAND_ROWS; b++)
          band_start[b + 1]++;
    for (size_t b = 0; b < bands; b++)
      band_start[b + 1] += band_start[b];
    band_faces = malloc((band_start[bands] + 1) * sizeof *band_faces);
  }
  if (!band_faces) {
    s = gf_error_set(err, GF_ERR_NOMEM, "out of memory binning %zu faces", mesh->face_count);
    goto fail;
  }
  {
    uint32_t *fill = malloc((bands + 1) * sizeof *fill);
    if (!fill) {
      s = gf_error_set(err, GF_ERR_NOMEM, "out of memory");
      goto fail;
    }
    memcpy(fill, band_start, (bands + 1) * sizeof *fill);
    for (size_t f = 0; f < mesh->face_count; f++)
      if (fs[2 * f] <= fs[2 * f + 1])
        for (int b = fs[2 * f] / BAND_ROWS; b <= fs[2 * f + 1] / BAND_ROWS; b++)
          band_faces[fill[b]++] = (uint32_t)f;
    free(fill);
  }
  raster_ctx c = {.mesh = mesh,
                  .img = img,
                  .normals = normals,
                  .band_start = band_start,
                  .band_faces = band_faces,
                  .band_count = bands,
                  .n = n,
                  .outside = outside,
                  .uncovered = uncovered,
                  .first_uncovered = first_uncovered};
  gf_parallel_for(gf_parallel_workers(opt.threads), bands, raster_band, &c);
  if (opt.progress)
    opt.progress(opt.progress_user, 0.8);

  size_t miss = 0;
  uint32_t first = UINT32_MAX;
  int nomem = 0;
  for (size_t b = 0; b < bands; b++) {
    if (uncovered[b] == SIZE_MAX) {
      nomem = 1;
      continue;
    }
    miss += uncovered[b];
    rep->outside_pixels += outside[b];
    if (first == UINT32_MAX && first_uncovered[b] != UINT32_MAX)
      first = first_uncovered[b];
  }
  if (nomem) {
    s = gf_error_set(err, GF_ERR_NOMEM, "out of memory rasterizing");
    goto fail;
  }
  if (miss) {
    uint32_t fx = first % n, fy = first / n;
    s = gf_error_set(err, GF_ERR_INVALID,
                     "the uv triangles do not cover the unit square: %zu of %u x %u pixels "
                     "are in no triangle (first: pixel (%u, %u), uv (%.9g, %.9g))",
                     miss, n, n, fx, fy, fx / (double)(n - 1), fy / (double)(n - 1));
    goto fail;
  }

  /* Pixels on a vertex's uv get the vertex itself: the resampling then
   * reproduces the input exactly (to float) wherever the grids meet. The
   * lowest vertex index wins, like the faces. */
  {
    snapped = calloc((size_t)n * n, 1);
    used = calloc(mesh->vertex_count + 1, 1);
    if (!snapped || !used) {
      s = gf_error_set(err, GF_ERR_NOMEM, "out of memory");
      goto fail;
    }
    for (size_t i = 0; i < 3 * mesh->face_count; i++)
      used[mesh->faces[i]] = 1;
    double scale = (double)(n - 1);
    for (size_t v = 0; v < mesh->vertex_count; v++) {
      if (!used[v])
        continue;
      double gx = mesh->uv[2 * v] * scale, gy = mesh->uv[2 * v + 1] * scale;
      double rx = floor(gx + 0.5), ry = floor(gy + 0.5);
      if (fabs(gx - rx) > SNAP_TOLERANCE || fabs(gy - ry) > SNAP_TOLERANCE)
        continue;
      size_t pixel = (size_t)ry * n + (size_t)rx;
      if (snapped[pixel])
        continue;
      snapped[pixel] = 1;
      rep->snapped_pixels++;
      for (int k = 0; k < 3; k++)
        img->positions[3 * pixel + k] = (float)(mesh->positions[3 * v + k] - img->origin[k]);
      if (img->normals)
        for (int k = 0; k < 3; k++)
          img->normals[3 * pixel + k] = normals[3 * v + k];
      if (img->colors)
        for (int k = 0; k < 3; k++)
          img->colors[3 * pixel + k] = mesh->colors[3 * v + k];
    }
  }
  if (img->normals && mesh->normals) {
    /* The mesh's own normals need not be unit length. */
    for (size_t i = 0; i < (size_t)n * n; i++) {
      float *q = img->normals + 3 * i;
      double l = sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2]);
      if (l > 0)
        for (int k = 0; k < 3; k++)
          q[k] = (float)(q[k] / l);
      else
        q[0] = q[1] = 0, q[2] = 1;
    }
  }

  gimage_seam seam;
  s = gimage_seam_analyze(mesh, &seam, err);
  if (!s)
    s = gimage_seam_apply(&seam, img, rep, err);
  gimage_seam_free(&seam);
  if (s)
    goto fail;
  gf_gimage_update_bounds(img);
  img->source_hash = gf_gimage_source_hash(mesh);
  if (opt.progress)
    opt.progress(opt.progress_user, 1.0);
  *out = img;
  img = NULL;
fail:
  free(fs), free(normals), free(band_start), free(band_faces), free(outside), free(uncovered);
  free(first_uncovered), free(snapped), free(used);
  gf_gimage_free(img);
  return s;
}
