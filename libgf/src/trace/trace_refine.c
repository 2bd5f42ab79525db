/* Refinement of a field lookup into the exact ray / geometry-image hit.
 *
 * The field gives, for the chords around a ray, the uv where they first hit
 * the surface; the ray's own hit lies near one of them on the image. From
 * each such seed (nearest along the ray first) a walk runs on the image:
 * test the triangles of the 3 x 3 quads around the current point exactly,
 * and when none is hit, take a Newton step on the current quad's bilinear
 * patch S(x, y) - the point where the ray meets the patch's tangent plane,
 * S + a S_x + b S_y = o + t d - and move there. On a smooth surface Newton
 * converges quadratically, so from a seed a few pixels off the walk reaches
 * the hit in one or two steps; the exact test then decides, so the answer is
 * the triangle mesh's own hit (the surface gf-view rasterizes), independent
 * of n wherever the walk gets there. A walk stops when Newton's point stays
 * in the current quad (the ray passes the surface by: a local miss), when it
 * comes back to a quad already tested (a cycle, or another seed's ground),
 * or after a bounded number of steps; then the next seed is tried.
 *
 * First hit: a window's nearest hit is the first only among the window's
 * triangles. A grazing ray crosses the mesh twice a few quads apart and the
 * walk may come upon the second crossing first; where the cut folds (the
 * octahedral sphere's border midpoints) a ray through the fold vertex meets
 * only an edge-on triangle of the window there and the next crossing,
 * behind the vertex, in it. So the walk's hit is a bound, not the answer:
 * the box hierarchy is traversed for anything hit before it (tr_refine_exact
 * with best set), which costs a few box tests per level, as it only enters
 * boxes the ray reaches before the hit.
 *
 * Seams: where Newton's step leaves the square, the walk goes on from the
 * border pixel's mate - the pixel on the cut's other side that holds
 * bitwise the same position, as gf-gimage makes them (gf/gimage.h) - so
 * that a hit just across the cut is found from a seed on this side. The
 * next Newton step, taken in the mate's own quad, finds the way on.
 *
 * The triangle test is the watertight one of Woop, Benthin and Wald
 * ("Watertight Ray/Triangle Intersection", JCGT 2(1), 2013) in double
 * precision: each vertex is sheared into the ray's frame once per window,
 * shared edges get exactly opposite edge functions, so a ray through an
 * edge between two tested triangles cannot slip through. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/border.h"
#include "common/ray_triangle.h"
#include "common/surface.h"
#include "trace_internal.h"

static void wray_setup(tr_wray *r, const double o[3], const double d[3], double tmin, double tmax) {
  /* The axes of common/ray_triangle.h's test; the shear itself stays in
   * double, on the float positions (shear below). */
  int kz = rt_major_axis_d(d[0], d[1], d[2]);
  r->kz = kz;
  rt_minor_axes(kz, &r->kx, &r->ky);
  r->sx = d[r->kx] / d[kz];
  r->sy = d[r->ky] / d[kz];
  r->sz = 1.0 / d[kz];
  memcpy(r->o, o, sizeof r->o);
  r->tmin = tmin;
  r->tmax = tmax;
}

/* A vertex in the ray's sheared frame. */
typedef struct wv {
  double x, y, z;
} wv;

static inline wv shear(const tr_wray *r, const float *p) {
  double a[3] = {p[0] - r->o[0], p[1] - r->o[1], p[2] - r->o[2]};
  wv v = {a[r->kx] - r->sx * a[r->kz], a[r->ky] - r->sy * a[r->kz], r->sz * a[r->kz]};
  return v;
}

/* Two-sided: every crossing counts, as in the field. */
static inline int tri_hit(const tr_wray *r, wv A, wv B, wv C, double *t, double *b1, double *b2) {
  double U = C.x * B.y - C.y * B.x;
  double V = A.x * C.y - A.y * C.x;
  double W = B.x * A.y - B.y * A.x;
  if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0))
    return 0;
  double det = U + V + W;
  if (det == 0)
    return 0;
  double tt = (U * A.z + V * B.z + W * C.z) / det;
  if (!(tt > r->tmin && tt <= r->tmax))
    return 0;
  *t = tt;
  *b1 = V / det;
  *b2 = W / det;
  return 1;
}

/* The nearest hit among the triangles of quads [x0, x1] x [y0, y1]; ties go
 * to the lower triangle index (gimage.h's order), so the result does not
 * depend on the path that led here. */
static void test_window(const gf_tracer *tr, const tr_wray *r, long x0, long x1, long y0, long y1,
                        tr_whit *best) {
  uint32_t N = tr->N;
  if (x0 < 0)
    x0 = 0;
  if (y0 < 0)
    y0 = 0;
  if (x1 > (long)N - 2)
    x1 = (long)N - 2;
  if (y1 > (long)N - 2)
    y1 = (long)N - 2;
  wv grid[4][4];
  for (long y = y0; y <= y1 + 1; y++)
    for (long x = x0; x <= x1 + 1; x++)
      grid[y - y0][x - x0] = shear(r, tr->pos + 3 * ((size_t)y * N + x));
  for (long y = y0; y <= y1; y++)
    for (long x = x0; x <= x1; x++) {
      wv p00 = grid[y - y0][x - x0], p10 = grid[y - y0][x - x0 + 1];
      wv p01 = grid[y - y0 + 1][x - x0], p11 = grid[y - y0 + 1][x - x0 + 1];
      double t, b1, b2;
      for (int upper = 0; upper < 2; upper++) {
        int ok = upper ? tri_hit(r, p00, p11, p01, &t, &b1, &b2)
                       : tri_hit(r, p00, p10, p11, &t, &b1, &b2);
        if (!ok)
          continue;
        int better = !best->found || t < best->t;
        if (!better && t == best->t) {
          uint64_t mine = 2 * ((uint64_t)y * (N - 1) + x) + upper;
          uint64_t theirs = 2 * ((uint64_t)best->qy * (N - 1) + best->qx) + best->upper;
          better = mine < theirs;
        }
        if (better) {
          best->found = 1;
          best->t = t;
          best->b1 = b1;
          best->b2 = b2;
          best->qx = (uint32_t)x;
          best->qy = (uint32_t)y;
          best->upper = upper;
        }
      }
    }
}

/* Newton's step on the bilinear patch of quad (qx, qy) at (fx, fy) in it:
 * solves a S_x + b S_y - t d = o - S. Returns 0 when the ray is parallel to
 * the tangent plane (or the patch is degenerate there). */
static int newton_step(const gf_tracer *tr, uint32_t qx, uint32_t qy, double fx, double fy,
                       const double o[3], const double d[3], double *a, double *b, double *dist) {
  uint32_t N = tr->N;
  const float *p00 = tr->pos + 3 * ((size_t)qy * N + qx), *p10 = p00 + 3,
              *p01 = p00 + 3 * (size_t)N, *p11 = p01 + 3;
  double S[3], Sx[3], Sy[3], rhs[3];
  for (int k = 0; k < 3; k++) {
    double e0 = (double)p10[k] - p00[k], e1 = (double)p11[k] - p01[k];
    double f0 = (double)p01[k] - p00[k], f1 = (double)p11[k] - p10[k];
    S[k] = p00[k] + fx * e0 + fy * f0 + fx * fy * (e1 - e0);
    Sx[k] = (1 - fy) * e0 + fy * e1;
    Sy[k] = (1 - fx) * f0 + fx * f1;
    rhs[k] = o[k] - S[k];
  }
  double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double along = (rhs[0] * d[0] + rhs[1] * d[1] + rhs[2] * d[2]) / dd;
  double perp[3] = {rhs[0] - along * d[0], rhs[1] - along * d[1], rhs[2] - along * d[2]};
  *dist = sqrt(perp[0] * perp[0] + perp[1] * perp[1] + perp[2] * perp[2]);
  /* Cramer's rule on the columns (Sx, Sy, -d). */
  double m[3] = {-d[0], -d[1], -d[2]};
  double c_ym[3] = {Sy[1] * m[2] - Sy[2] * m[1], Sy[2] * m[0] - Sy[0] * m[2],
                    Sy[0] * m[1] - Sy[1] * m[0]};
  double det = Sx[0] * c_ym[0] + Sx[1] * c_ym[1] + Sx[2] * c_ym[2];
  double scale = sqrt((Sx[0] * Sx[0] + Sx[1] * Sx[1] + Sx[2] * Sx[2]) *
                      (Sy[0] * Sy[0] + Sy[1] * Sy[1] + Sy[2] * Sy[2]) *
                      (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
  if (!(fabs(det) > 1e-9 * scale))
    return 0;
  double c_rm[3] = {rhs[1] * m[2] - rhs[2] * m[1], rhs[2] * m[0] - rhs[0] * m[2],
                    rhs[0] * m[1] - rhs[1] * m[0]};
  *a = (rhs[0] * c_ym[0] + rhs[1] * c_ym[1] + rhs[2] * c_ym[2]) / det;
  *b = (Sx[0] * c_rm[0] + Sx[1] * c_rm[1] + Sx[2] * c_rm[2]) / det;
  return isfinite(*a) && isfinite(*b);
}

static int was_visited(const tr_visited *v, uint32_t x, uint32_t y) {
  for (int i = 0; i < v->count; i++)
    if (v->x[i] == x && v->y[i] == y)
      return 1;
  return 0;
}

static uint32_t clamp_quad(double c, uint32_t N) {
  if (!(c > 0))
    return 0;
  if (c >= N - 2)
    return N - 2;
  return (uint32_t)c;
}

/* Where the step from (x, y) by (a, b) leaves the square [0, N-1]^2: the
 * border pixel nearest the exit point, or 0 when the step stays inside. */
static int exit_pixel(uint32_t N, double x, double y, double a, double b, uint32_t *px,
                      uint32_t *py) {
  double m = N - 1, s = 1;
  if (x + a < 0)
    s = fmin(s, -x / a);
  if (x + a > m)
    s = fmin(s, (m - x) / a);
  if (y + b < 0)
    s = fmin(s, -y / b);
  if (y + b > m)
    s = fmin(s, (m - y) / b);
  if (s >= 1)
    return 0;
  double ex = x + s * a, ey = y + s * b;
  long ix = lround(ex), iy = lround(ey);
  ix = ix < 0 ? 0 : ix > (long)m ? (long)m : ix;
  iy = iy < 0 ? 0 : iy > (long)m ? (long)m : iy;
  /* Snap the exit side exactly onto the border. */
  if (x + a < 0 && s == -x / a)
    ix = 0;
  if (x + a > m && s == (m - x) / a)
    ix = (long)m;
  if (y + b < 0 && s == -y / b)
    iy = 0;
  if (y + b > m && s == (m - y) / b)
    iy = (long)m;
  if (ix != 0 && ix != (long)m && iy != 0 && iy != (long)m)
    return 0;
  *px = (uint32_t)ix;
  *py = (uint32_t)iy;
  return 1;
}

static int walk(const gf_tracer *tr, const tr_wray *r, const double o[3], const double d[3],
                double x, double y, tr_visited *vis, tr_whit *best) {
  uint32_t N = tr->N;
  double max_step = (N - 1) / 8.0 > 4 ? (N - 1) / 8.0 : 4;
  double closest = INFINITY;
  int stalls = 0;
  for (int step = 0; step <= TR_MAX_STEPS; step++) {
    uint32_t qx = clamp_quad(x, N), qy = clamp_quad(y, N);
    if (was_visited(vis, qx, qy) || vis->count >= TR_MAX_VISITED)
      return 0;
    vis->x[vis->count] = qx;
    vis->y[vis->count] = qy;
    vis->count++;
    test_window(tr, r, (long)qx - 1, (long)qx + 1, (long)qy - 1, (long)qy + 1, best);

    if (best->found)
      return 1;
    double fx = x - qx, fy = y - qy;
    fx = fx < 0 ? 0 : fx > 1 ? 1 : fx;
    fy = fy < 0 ? 0 : fy > 1 ? 1 : fy;
    double a, b;
    double dist;
    if (!newton_step(tr, qx, qy, fx, fy, o, d, &a, &b, &dist))
      return 0;
    /* Newton closes in on a hit fast; a ray that passes the surface by
     * makes it wander instead. */
    if (dist < 0.7 * closest)
      stalls = 0;
    else if (++stalls >= 2)
      return 0;
    if (dist < closest)
      closest = dist;
    double len = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
    if (len > max_step) {
      a *= max_step / len;
      b *= max_step / len;
    }
    uint32_t bx, by;
    if (exit_pixel(N, qx + fx, qy + fy, a, b, &bx, &by)) {
      /* Across the seam: the first mate whose quad is still untested. */
      uint32_t k = gf_border_index(N, bx, by), m = (uint32_t)tr->mate[k];
      int jumped = 0;
      for (; m != k; m = (uint32_t)tr->mate[m]) {
        uint32_t mx, my;
        gf_border_pixel(N, m, &mx, &my);
        if (was_visited(vis, clamp_quad(mx, N), clamp_quad(my, N)))
          continue;
        x = mx;
        y = my;
        jumped = 1;
        break;
      }
      if (jumped)
        continue;
    }
    x = qx + fx + a;
    y = qy + fy + b;
    x = x < 0 ? 0 : x > N - 1 ? N - 1 : x;
    y = y < 0 ? 0 : y > N - 1 ? N - 1 : y;
    if (clamp_quad(x, N) == qx && clamp_quad(y, N) == qy)
      return 0;
  }
  return 0;
}

void tr_normal_at(const gf_tracer *tr, uint32_t qx, uint32_t qy, int upper, double x, double y,
                  double n[3]) {
  uint32_t N = tr->N;
  if (tr->nrm) {
    gf_surface_eval(tr->nrm, N, x / (N - 1), y / (N - 1), n);
  } else {
    const float *p00 = tr->pos + 3 * ((size_t)qy * N + qx), *p10 = p00 + 3,
                *p01 = p00 + 3 * (size_t)N, *p11 = p01 + 3;
    const float *b = upper ? p11 : p10, *c = upper ? p01 : p11;
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
      e1[k] = (double)b[k] - p00[k];
      e2[k] = (double)c[k] - p00[k];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  }
  double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (len > 0)
    for (int k = 0; k < 3; k++)
      n[k] /= len;
}

static int seed_before(const tr_seed *a, const tr_seed *b, double tmin) {
  int ta = !(a->t > tmin), tb = !(b->t > tmin);
  if (ta != tb)
    return ta < tb;
  return ta ? a->t > b->t : a->t < b->t;
}

void tr_refine_begin(tr_refine_state *st, const gf_tracer *tr, const double o[3], const double d[3],
                     double tmin, double tmax) {
  memset(st, 0, sizeof *st);
  st->tr = tr;
  memcpy(st->o, o, sizeof st->o);
  memcpy(st->d, d, sizeof st->d);
  wray_setup(&st->r, o, d, tmin, tmax);
  double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  st->slack = 2 * tr->box_diagonal / tr->n / len;
}

int tr_refine_walk(tr_refine_state *st, tr_seed *seeds, int count) {
  const gf_tracer *tr = st->tr;
  double tmin = st->r.tmin, tmax = st->r.tmax;
  /* Seeds ahead of tmin first, nearest first: the front surface is tried
   * before what it hides. Then those a little behind tmin (their surface
   * may still cross the ray just ahead), nearest to tmin first. */
  for (int i = 1; i < count; i++) {
    tr_seed s = seeds[i];
    int j = i;
    for (; j > 0 && seed_before(&s, &seeds[j - 1], tmin); j--)
      seeds[j] = seeds[j - 1];
    seeds[j] = s;
  }
  int walks = 0;
  for (int i = 0; i < count && walks < TR_MAX_WALKS && !st->best.found; i++) {
    /* Seeds farther than two cells behind tmin (or beyond tmax) cannot lead
     * to a hit in range any sooner than the others. */
    if (seeds[i].t < tmin - st->slack || seeds[i].t > tmax + st->slack)
      continue;
    if (was_visited(&st->vis, clamp_quad(seeds[i].x, tr->N), clamp_quad(seeds[i].y, tr->N)))
      continue;
    walks++;
    walk(tr, &st->r, st->o, st->d, seeds[i].x, seeds[i].y, &st->vis, &st->best);
  }
  /* The walks' hit bounds the first one (see the top of this file). */
  if (st->best.found)
    tr_refine_exact(st);
  return st->best.found;
}

/* The ray against the hierarchy's boxes, padded by a hair (the triangle
 * test runs in double on the same floats, so a hit can lie only
 * rounding-close outside its quad's box). Per axis, the box face the ray
 * meets first and the origin shifted by the pad towards it: the slab test
 * is then two products an axis, without a branch on the ray's sign. A zero
 * direction component has inv = +inf: the products are -inf/+inf inside the
 * slab, the same infinity outside it (a miss), and NaN exactly on a padded
 * face, which the comparisons below leave out (inside, as for a box face). */
typedef struct slabs {
  double inv[3], near_o[3], far_o[3];
  int near_k[3], far_k[3];
} slabs;

static void slabs_setup(slabs *sl, const double o[3], const double d[3], double pad) {
  for (int k = 0; k < 3; k++) {
    int neg = d[k] < 0;
    sl->inv[k] = d[k] != 0 ? 1.0 / d[k] : INFINITY;
    sl->near_k[k] = neg ? 3 + k : k;
    sl->far_k[k] = neg ? k : 3 + k;
    sl->near_o[k] = neg ? o[k] - pad : o[k] + pad;
    sl->far_o[k] = neg ? o[k] + pad : o[k] - pad;
  }
}

/* The entry t of a node's box, or INFINITY when it is missed within
 * (t0, t1]. */
static inline double box_entry(const slabs *sl, const float *box, double t0, double t1) {
  for (int k = 0; k < 3; k++) {
    double a = (box[sl->near_k[k]] - sl->near_o[k]) * sl->inv[k];
    double b = (box[sl->far_k[k]] - sl->far_o[k]) * sl->inv[k];
    t0 = a > t0 ? a : t0;
    t1 = b < t1 ? b : t1;
  }
  return t0 <= t1 ? t0 : INFINITY;
}

/* Whether quad (x, y) lies in a window the walks tested: its triangles are
 * already in st->best. */
static int tested(const tr_visited *v, uint32_t x, uint32_t y) {
  for (int i = 0; i < v->count; i++)
    if (x + 1 >= v->x[i] && x <= v->x[i] + 1 && y + 1 >= v->y[i] && y <= v->y[i] + 1)
      return 1;
  return 0;
}

int tr_refine_exact(tr_refine_state *st) {
  const gf_tracer *tr = st->tr;
  slabs sl;
  slabs_setup(&sl, st->o, st->d, 1e-7 * tr->box_diagonal);
  double tmin = st->r.tmin;
  struct {
    uint32_t level, x, y;
    double t;
  } stack[4 * 16 + 4];
  int top = 0;
  uint32_t L = tr->layout.levels - 1;
  double t = box_entry(&sl, tr->tree + 6 * tr->layout.offset[L], tmin, st->r.tmax);
  if (t == INFINITY)
    return st->best.found;
  stack[top].level = L;
  stack[top].x = stack[top].y = 0;
  stack[top].t = t;
  top++;
  while (top > 0) {
    top--;
    uint32_t level = stack[top].level, x = stack[top].x, y = stack[top].y;
    double limit = st->best.found ? st->best.t : st->r.tmax;
    if (stack[top].t > limit)
      continue;
    if (level == 0) {
      if (!tested(&st->vis, x, y))
        test_window(tr, &st->r, x, x, y, y, &st->best);
      continue;
    }
    /* Children nearest last on the stack, so that they are taken first. */
    uint32_t cs = tr->layout.side[level - 1];
    const float *child = tr->tree + 6 * tr->layout.offset[level - 1];
    int first = top;
    for (uint32_t cy = 2 * y; cy < 2 * y + 2 && cy < cs; cy++)
      for (uint32_t cx = 2 * x; cx < 2 * x + 2 && cx < cs; cx++) {
        double ct = box_entry(&sl, child + 6 * ((size_t)cy * cs + cx), tmin, limit);
        if (ct == INFINITY)
          continue;
        int j = top++;
        for (; j > first && stack[j - 1].t < ct; j--)
          stack[j] = stack[j - 1];
        stack[j].level = level - 1;
        stack[j].x = cx;
        stack[j].y = cy;
        stack[j].t = ct;
      }
  }
  return st->best.found;
}

void tr_refine_end(const tr_refine_state *st, gf_trace_hit *hit) {
  const gf_tracer *tr = st->tr;
  const tr_whit *best = &st->best;
  uint32_t N = tr->N;
  double x, y;
  if (best->upper) {
    x = best->qx + best->b1;
    y = best->qy + best->b1 + best->b2;
  } else {
    x = best->qx + best->b1 + best->b2;
    y = best->qy + best->b2;
  }
  hit->hit = 1;
  hit->t = best->t;
  for (int k = 0; k < 3; k++)
    hit->position[k] = st->o[k] + best->t * st->d[k];
  hit->uv[0] = x / (N - 1);
  hit->uv[1] = y / (N - 1);
  tr_normal_at(tr, best->qx, best->qy, best->upper, x, y, hit->normal);
}
