/* Reading the seam contract back from any mesh with uv on the unit square
 * (gf_param_border_find): the border loop, its perimeter coordinates and
 * the mated runs that make a geometry image watertight (formats/mesh-uv.md).
 * Everything here is checked, so untrusted meshes only ever get an error. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/array.h"
#include "param_internal.h"

void gf_param_border_free(gf_param_border *b) {
  if (!b)
    return;
  free(b->vertices);
  free(b->sigma);
  free(b->seams);
  free(b);
}

static uint64_t bits(double x) {
  uint64_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

/* Border edges sorted by the bit patterns of (source position, target position). */
typedef struct bedge {
  uint64_t key[6];
  uint32_t index; /* position along the loop */
} bedge;

static int key_cmp(const uint64_t *a, const uint64_t *b) {
  for (int k = 0; k < 6; k++)
    if (a[k] != b[k])
      return a[k] < b[k] ? -1 : 1;
  return 0;
}

static int bedge_cmp(const void *pa, const void *pb) {
  const bedge *a = pa, *b = pb;
  int c = key_cmp(a->key, b->key);
  return c ? c : (a->index > b->index) - (a->index < b->index);
}

static int u64_cmp(const void *pa, const void *pb) {
  uint64_t a = *(const uint64_t *)pa, b = *(const uint64_t *)pb;
  return (a > b) - (a < b);
}

int gf_param_border_sigma(double u, double v, double tolerance, double *sigma) {
  double lo = -tolerance, hi = 1 + tolerance;
  if (!(u >= lo && u <= hi && v >= lo && v <= hi))
    return 0; /* NaN too */
  double s;
  if (fabs(v) <= tolerance)
    s = u;
  else if (fabs(u - 1) <= tolerance)
    s = 1 + v;
  else if (fabs(v - 1) <= tolerance)
    s = 3 - u;
  else if (fabs(u) <= tolerance)
    s = 4 - v;
  else
    return 0;
  if (s >= 4)
    s -= 4;
  *sigma = s;
  return 1;
}

unsigned gf_param_seam_step_of(double x, double tolerance, int max_log2) {
  x = fmod(x, 4.0);
  for (int j = 0; j <= max_log2 && j < 31; j++) {
    double L = (double)(1u << j), k = x * L;
    if (fabs(k - floor(k + 0.5)) <= tolerance * L)
      return 1u << j;
  }
  return 0;
}

static int sigma_of(const double *t, double tolerance, double *s) {
  return gf_param_border_sigma(t[0], t[1], tolerance, s);
}

static double mod4(double x) {
  while (x < 0)
    x += 4;
  while (x >= 4)
    x -= 4;
  return x;
}

/* The mated runs of the border: b->seams and b->mirrored from mate[] (per
 * border edge, PM_NONE: none); mirrored sigma may differ by tol. GF_ERR_NOMEM
 * comes without a message (the caller says what was being read). */
static gf_status find_runs(gf_param_border *b, const uint32_t *mate, double tol, gf_error *err) {
  size_t nb = b->count;
  gf_status s = GF_OK;
  /* Runs: break at vertex i (between edges i - 1 and i) unless both edges
   * are mated, their mates are consecutive in reverse, and the run does not
   * fold back onto itself there. */
  size_t first_break = PM_NONE, mated = 0;
  uint8_t *brk = malloc(nb);
  if (!brk)
    return GF_ERR_NOMEM;
  for (size_t i = 0; i < nb; i++) {
    size_t p = (i + nb - 1) % nb;
    int cont = mate[p] != PM_NONE && mate[i] != PM_NONE && mate[i] == (mate[p] + nb - 1) % nb &&
               mate[p] != i;
    brk[i] = !cont;
    if (brk[i] && first_break == PM_NONE)
      first_break = i;
    if (mate[i] != PM_NONE)
      mated++;
  }
  b->open_edges = nb - mated;
  if (mated && first_break == PM_NONE) {
    s = gf_error_set(err, GF_ERR_INVALID, "the seam has no endpoint");
    goto done;
  }
  b->mirrored = 1;
  size_t cap = 0;
  for (size_t k = 0; mated && k < nb; k++) {
    size_t i = (first_break + k) % nb;
    if (!brk[i] || mate[i] == PM_NONE)
      continue;
    size_t len = 1;
    while (!brk[(i + len) % nb])
      len++;
    size_t last = (i + len - 1) % nb, bstart = mate[last];
    if (!brk[bstart] || (size_t)((mate[i] + 1) % nb) != (bstart + len) % nb) {
      b->mirrored = 0; /* mates of one run straddle a break: not a clean pair */
      continue;
    }
    if (bstart < i)
      continue; /* recorded from the other side */
    double a0 = b->sigma[i], b0 = b->sigma[bstart];
    double la = mod4(b->sigma[(i + len) % nb] - a0), lb = mod4(b->sigma[(bstart + len) % nb] - b0);
    if (la == 0)
      la = 4;
    if (lb == 0)
      lb = 4;
    int mirrored = fabs(la - lb) <= tol;
    for (size_t j = 0; j <= len && mirrored; j++) {
      double xa = mod4(b->sigma[(i + j) % nb] - a0);
      double xb = mod4(b->sigma[(bstart + len - j) % nb] - b0);
      if (j == len)
        xa = la;
      if (j == 0)
        xb = lb;
      mirrored = fabs(xa + xb - la) <= tol;
    }
    if (!mirrored)
      b->mirrored = 0;
    s = gf_array_grow((void **)&b->seams, &cap, b->seam_count + 1, sizeof *b->seams);
    if (s)
      goto done;
    b->seams[b->seam_count++] = (gf_param_seam){.a0 = a0,
                                                .b0 = b0,
                                                .length = la,
                                                .a_first = i,
                                                .b_first = bstart,
                                                .edges = len,
                                                .mirrored = mirrored};
  }
done:
  free(brk);
  return s;
}

/* The seam step of the border: the coarsest 1/L holding every run's ends,
 * 0 when some end is on no grid up to 2^max_log2. */
static unsigned border_seam_step(const gf_param_border *b, double tol, int max_log2) {
  unsigned step = 1;
  for (size_t k = 0; k < b->seam_count; k++) {
    const gf_param_seam *sm = &b->seams[k];
    const double ends[4] = {sm->a0, sm->a0 + sm->length, sm->b0, sm->b0 + sm->length};
    for (int j = 0; j < 4; j++) {
      unsigned L = gf_param_seam_step_of(ends[j], tol, max_log2);
      if (!L)
        return 0;
      if (L > step)
        step = L;
    }
  }
  return step;
}

gf_status gf_param_border_find(const gf_mesh *m, gf_param_border **out, gf_error *err) {
  return gf_param_border_read(m, NULL, out, err);
}

gf_status gf_param_border_read(const gf_mesh *m, const gf_param_border_options *opt,
                               gf_param_border **out, gf_error *err) {
  *out = NULL;
  const double tol = opt ? opt->tolerance : 0;
  const int max_log2 = opt && opt->max_step_log2 > 0 ? opt->max_step_log2 : GF_PARAM_UV_BITS;
  if (!m || !(tol >= 0 && tol < 0.125) || max_log2 > 30)
    return gf_error_set(err, GF_ERR_ARGUMENT, "border reader: need a mesh, a tolerance in "
                                              "[0, 1/8) and a seam step of at most 2^30");
  if (!m->uv)
    return gf_error_set(err, GF_ERR_INVALID, "the mesh has no uv");
  size_t nf = m->face_count, nv = m->vertex_count, nh = 3 * nf;
  for (size_t i = 0; i < nh; i++)
    if (m->faces[i] >= nv)
      return gf_error_set(err, GF_ERR_INVALID, "face %zu names vertex %u of %zu", i / 3,
                          m->faces[i], nv);
  gf_status s = GF_OK;
  uint64_t *dir = malloc((nh ? nh : 1) * sizeof *dir);
  uint32_t *next = NULL, *loop = NULL, *mate = NULL;
  bedge *be = NULL;
  gf_param_border *b = calloc(1, sizeof *b);
  if (!dir || !b)
    goto nomem;
  for (size_t i = 0; i < nh; i++) {
    uint64_t a = m->faces[i], c = m->faces[i % 3 == 2 ? i - 2 : i + 1];
    dir[i] = a << 32 | c;
  }
  qsort(dir, nh, sizeof *dir, u64_cmp);
  next = malloc((nv + 1) * sizeof *next);
  if (!next)
    goto nomem;
  for (size_t v = 0; v < nv; v++)
    next[v] = PM_NONE;
  size_t nb = 0;
  for (size_t i = 0; i < nh; i++) {
    if (i + 1 < nh && dir[i + 1] == dir[i]) {
      s = gf_error_set(err, GF_ERR_INVALID, "edge %u-%u is used twice in one direction",
                       (unsigned)(dir[i] >> 32), (unsigned)(dir[i] & 0xffffffffu));
      goto fail;
    }
    uint64_t rev = (dir[i] & 0xffffffffu) << 32 | dir[i] >> 32;
    if (bsearch(&rev, dir, nh, sizeof *dir, u64_cmp))
      continue;
    uint32_t a = (uint32_t)(dir[i] >> 32), c = (uint32_t)(dir[i] & 0xffffffffu);
    if (next[a] != PM_NONE) {
      s = gf_error_set(err, GF_ERR_INVALID, "the border passes vertex %u twice", a);
      goto fail;
    }
    next[a] = c;
    nb++;
  }
  if (nb < 3) {
    s = gf_error_set(err, GF_ERR_INVALID, "the mesh has no border loop");
    goto fail;
  }
  /* Follow the loop from any border vertex. */
  loop = malloc(nb * sizeof *loop);
  b->sigma = malloc(nb * sizeof *b->sigma);
  b->vertices = malloc(nb * sizeof *b->vertices);
  if (!loop || !b->sigma || !b->vertices)
    goto nomem;
  uint32_t v0 = PM_NONE;
  for (size_t v = 0; v < nv && v0 == PM_NONE; v++)
    if (next[v] != PM_NONE)
      v0 = (uint32_t)v;
  size_t count = 0;
  for (uint32_t v = v0; count < nb; v = next[v]) {
    if (v == PM_NONE || (count > 0 && v == v0))
      break;
    loop[count++] = v;
  }
  if (count != nb || next[loop[nb - 1]] != v0) {
    s = gf_error_set(err, GF_ERR_INVALID,
                     "the border is not one loop (%zu of %zu border edges in the first)", count,
                     nb);
    goto fail;
  }
  /* Perimeter coordinates, starting at the smallest. */
  size_t start = 0;
  double smin = 5;
  for (size_t i = 0; i < nb; i++) {
    double sg;
    if (!sigma_of(m->uv + 2 * (size_t)loop[i], tol, &sg)) {
      s = gf_error_set(err, GF_ERR_INVALID,
                       "border vertex %u has uv (%.17g, %.17g), off the "
                       "square's border",
                       loop[i], m->uv[2 * (size_t)loop[i]], m->uv[2 * (size_t)loop[i] + 1]);
      goto fail;
    }
    if (sg < smin)
      smin = sg, start = i;
  }
  for (size_t i = 0; i < nb; i++) {
    b->vertices[i] = loop[(start + i) % nb];
    sigma_of(m->uv + 2 * (size_t)b->vertices[i], tol, &b->sigma[i]);
    if (i > 0 && !(b->sigma[i] > b->sigma[i - 1])) {
      s = gf_error_set(err, GF_ERR_INVALID,
                       "the border does not run counter-clockwise once around the square "
                       "(at vertex %u)",
                       b->vertices[i]);
      goto fail;
    }
  }
  b->count = nb;
  /* Mates by bitwise positions. */
  be = malloc(nb * sizeof *be);
  mate = malloc(nb * sizeof *mate);
  if (!be || !mate)
    goto nomem;
  for (size_t i = 0; i < nb; i++) {
    const double *p = m->positions + 3 * (size_t)b->vertices[i];
    const double *q = m->positions + 3 * (size_t)b->vertices[(i + 1) % nb];
    for (int k = 0; k < 3; k++)
      be[i].key[k] = bits(p[k]), be[i].key[3 + k] = bits(q[k]);
    be[i].index = (uint32_t)i;
    mate[i] = PM_NONE;
  }
  qsort(be, nb, sizeof *be, bedge_cmp);
  for (size_t i = 0; i < nb; i++) {
    const double *p = m->positions + 3 * (size_t)b->vertices[i];
    const double *q = m->positions + 3 * (size_t)b->vertices[(i + 1) % nb];
    uint64_t want[6];
    for (int k = 0; k < 3; k++)
      want[k] = bits(q[k]), want[3 + k] = bits(p[k]);
    size_t lo = 0, hi = nb;
    while (lo < hi) {
      size_t mid = (lo + hi) / 2;
      if (key_cmp(be[mid].key, want) < 0)
        lo = mid + 1;
      else
        hi = mid;
    }
    size_t found = 0;
    for (size_t j = lo; j < nb && !key_cmp(be[j].key, want); j++) {
      if (be[j].index == i)
        continue;
      mate[i] = be[j].index;
      found++;
    }
    if (found > 1) {
      s = gf_error_set(err, GF_ERR_INVALID,
                       "border edge %u-%u has %zu candidate mates: distinct vertices share "
                       "positions",
                       b->vertices[i], b->vertices[(i + 1) % nb], found);
      goto fail;
    }
  }
  for (size_t i = 0; i < nb; i++)
    if (mate[i] != PM_NONE && mate[mate[i]] != i) {
      s = gf_error_set(err, GF_ERR_INVALID, "border edges pair up inconsistently");
      goto fail;
    }
  s = find_runs(b, mate, tol, err);
  if (s == GF_ERR_NOMEM)
    goto nomem;
  if (s)
    goto fail;
  b->seam_step = border_seam_step(b, tol, max_log2);
  *out = b;
  b = NULL;
  goto done;
nomem:
  s = gf_error_set(err, GF_ERR_NOMEM, "out of memory reading the border of %zu faces", nf);
fail:
done:
  gf_param_border_free(b);
  free(dir);
  free(next);
  free(loop);
  free(mate);
  free(be);
  return s;
}

long gf_param_mirror_pixel(long c, long k, long per) { return ((c - k) % per + per) % per; }

static int near_integer(double x, double tolerance, long *out) {
  double r = floor(x + 0.5);
  *out = (long)r;
  return fabs(x - r) <= tolerance;
}

int gf_param_seam_pixels_of(const gf_param_seam *sm, uint32_t size, double tol,
                            gf_param_seam_pixels *px) {
  memset(px, 0, sizeof *px);
  px->last = -1;
  if (!sm || size < 2 || !(tol >= 0 && tol < 0.5))
    return 0;
  double M = (double)size - 1, K0 = sm->a0 * M, T0 = sm->b0 * M, Ln = sm->length * M;
  double K1 = K0 + Ln, T1 = T0 + Ln;
  long e[4];
  if (!near_integer(K0 + T1, tol, &px->c))
    return 0;
  int g0 = near_integer(K0, tol, &e[0]), g1 = near_integer(K1, tol, &e[1]);
  px->on_grid = g0 && g1 && near_integer(T0, tol, &e[2]) && near_integer(T1, tol, &e[3]);
  /* A run that starts where its mate ends folds back there: a leaf. */
  int leaf0 = fabs(remainder(K0 - T1, 4 * M)) <= tol;
  int leaf1 = fabs(remainder(K1 - T0, 4 * M)) <= tol;
  px->nodes_on_grid = (leaf0 || g0) && (leaf1 || g1);
  px->first = (long)ceil(K0 - tol);
  px->last = (long)floor(K1 + tol);
  return 1;
}

long gf_param_border_mate_pixel(const gf_param_border *b, uint32_t size, long k) {
  if (!b || size < 2)
    return -1;
  long per = 4 * ((long)size - 1);
  if (k < 0 || k >= per)
    return -1;
  for (size_t i = 0; i < b->seam_count; i++) {
    gf_param_seam_pixels px;
    if (!gf_param_seam_pixels_of(&b->seams[i], size, 0, &px) || !px.on_grid)
      continue;
    long len = px.last - px.first, b0 = px.c - px.last; /* run B's first pixel */
    if (((k - px.first) % per + per) % per <= len || ((k - b0) % per + per) % per <= len)
      return gf_param_mirror_pixel(px.c, k, per);
  }
  return -1;
}
