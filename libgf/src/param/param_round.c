/* Rounding a solved map onto the 2^-24 grid of gf-param's output and
 * checking every triangle's orientation exactly (pm_orient2d): rounding can
 * flatten or flip the triangles of a strongly compressed region, so the
 * vertices of those get nudged to a neighbouring grid point first. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "param_internal.h"

static double grid_round(double x) {
  if (!(x > 0))
    return 0; /* NaN too */
  if (x >= 1)
    return 1;
  return (double)llround(x * (double)PM_UV_ONE) / (double)PM_UV_ONE;
}

static size_t count_bad(const pm_mesh *d, const double *uv) {
  size_t bad = 0;
  for (uint32_t f = 0; f < d->nf; f++) {
    const uint32_t *F = d->faces + 3 * (size_t)f;
    if (pm_orient2d(uv + 2 * (size_t)F[0], uv + 2 * (size_t)F[1], uv + 2 * (size_t)F[2]) <= 0)
      bad++;
  }
  return bad;
}

/* Rounds the interior uv onto the grid and nudges the vertices of triangles
 * that rounding made flat or flipped to a neighbouring grid point (or their
 * ring's centre) that makes every incident triangle positive. Returns the
 * number of bad triangles left. */
size_t pm_round_and_repair(const pm_mesh *d, const uint8_t *fixed, const double *raw,
                               double *uv) {
  size_t nv = d->nv, nf = d->nf;
  for (size_t v = 0; v < nv; v++)
    if (!fixed[v]) {
      uv[2 * v] = grid_round(raw[2 * v]);
      uv[2 * v + 1] = grid_round(raw[2 * v + 1]);
    }
  size_t bad = count_bad(d, uv);
  if (!bad)
    return 0;
  /* Faces around each vertex (CSR); without memory the triangles stay bad. */
  uint32_t *fstart = calloc(nv + 2, sizeof *fstart), *flist = malloc(3 * nf * sizeof *flist);
  uint32_t *fill = malloc((nv + 1) * sizeof *fill);
  if (!fstart || !flist || !fill)
    goto done;
  for (size_t i = 0; i < 3 * nf; i++)
    fstart[d->faces[i] + 1]++;
  for (size_t v = 0; v < nv; v++)
    fstart[v + 1] += fstart[v];
  memcpy(fill, fstart, (nv + 1) * sizeof *fill);
  for (size_t i = 0; i < 3 * nf; i++)
    flist[fill[d->faces[i]]++] = (uint32_t)(i / 3);
  const double step = 1.0 / (double)PM_UV_ONE;
  for (int pass = 0; pass < 8 && bad; pass++) {
    for (uint32_t f = 0; f < nf; f++) {
      const uint32_t *F = d->faces + 3 * (size_t)f;
      if (pm_orient2d(uv + 2 * (size_t)F[0], uv + 2 * (size_t)F[1], uv + 2 * (size_t)F[2]) > 0)
        continue;
      for (int k = 0; k < 3; k++) {
        uint32_t v = F[k];
        if (fixed[v])
          continue;
        double keep[2] = {uv[2 * (size_t)v], uv[2 * (size_t)v + 1]};
        double cand[11][2];
        int nc = 0;
        for (int dx = -1; dx <= 1; dx++)
          for (int dy = -1; dy <= 1; dy++)
            if (dx || dy) {
              cand[nc][0] = keep[0] + dx * step;
              cand[nc++][1] = keep[1] + dy * step;
            }
        { /* centre of the ring's vertices */
          double cx = 0, cy = 0;
          int n = 0;
          for (uint32_t i = fstart[v]; i < fstart[v + 1]; i++)
            for (int j = 0; j < 3; j++) {
              uint32_t w = d->faces[3 * (size_t)flist[i] + j];
              if (w == v)
                continue;
              cx += uv[2 * (size_t)w];
              cy += uv[2 * (size_t)w + 1];
              n++;
            }
          if (n) {
            cand[nc][0] = grid_round(cx / n);
            cand[nc++][1] = grid_round(cy / n);
          }
        }
        for (int c = 0; c < nc; c++) {
          if (!(cand[c][0] > 0 && cand[c][0] < 1 && cand[c][1] > 0 && cand[c][1] < 1))
            continue;
          uv[2 * (size_t)v] = cand[c][0];
          uv[2 * (size_t)v + 1] = cand[c][1];
          int ok = 1;
          for (uint32_t i = fstart[v]; i < fstart[v + 1] && ok; i++) {
            const uint32_t *G = d->faces + 3 * (size_t)flist[i];
            ok = pm_orient2d(uv + 2 * (size_t)G[0], uv + 2 * (size_t)G[1], uv + 2 * (size_t)G[2]) >
                 0;
          }
          if (ok)
            break;
          uv[2 * (size_t)v] = keep[0];
          uv[2 * (size_t)v + 1] = keep[1];
        }
      }
    }
    bad = count_bad(d, uv);
  }
done:
  free(fstart);
  free(flist);
  free(fill);
  return bad;
}
