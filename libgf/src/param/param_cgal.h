/* The C side of gf-param's only C++ file, param_cgal.cpp: CGAL's
 * Surface_mesh_parameterization methods with a fixed border, and an Eigen
 * sparse solver for gf's own reweighted maps. No C++ type crosses this
 * header; no exception leaves it. Not installed. */
#ifndef GF_PARAM_CGAL_H
#define GF_PARAM_CGAL_H

#include <stddef.h>
#include <stdint.h>

#include "gf/param.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the solvers below return besides 0: the caller maps PM_SOLVE_NOMEM to
 * GF_ERR_NOMEM, which a user can act on (less input, more memory), unlike a
 * numerical failure. */
enum { PM_SOLVE_FAILED = 1, PM_SOLVE_NOMEM = 2 };

/* Maps the disk (nv vertices, nf counter-clockwise faces) with one of CGAL's
 * fixed-border methods (GF_PARAM_CONFORMAL, MEAN_VALUE, TUTTE, AUTHALIC,
 * ITERATIVE_AUTHALIC, LSCM). The vertices with fixed[v] != 0 are the border;
 * their uv[2v], uv[2v+1] are inputs, the others are written. Returns 0, or
 * PM_SOLVE_FAILED or PM_SOLVE_NOMEM with a message in msg. `iterations` is
 * for ITERATIVE_AUTHALIC. */
int pm_cgal_solve(gf_param_method method, size_t nv, const double *pos, size_t nf,
                  const uint32_t *faces, const uint8_t *fixed, double *uv, unsigned iterations,
                  char *msg, size_t msg_size);

/* A sparse square system of fixed pattern, factored anew for each set of
 * values: Eigen's SimplicialLLT (Cholesky, AMD ordering) when symmetric
 * positive definite (then only the pattern's lower triangle, column <= row,
 * is read), else SparseLU with COLAMD. The ordering and symbolic analysis
 * are done once, on the first solve. */
typedef struct pm_lsolver pm_lsolver;

/* rowptr: n + 1 offsets into cols; cols sorted within each row. NULL when out
 * of memory. */
pm_lsolver *pm_lsolver_create(uint32_t n, const uint32_t *rowptr, const uint32_t *cols,
                              int symmetric);

/* Factors `values` (rowptr[n] of them, in pattern order) and solves for two
 * right-hand sides b[0..n) and b[n..2n) into x likewise. Returns 0,
 * PM_SOLVE_FAILED when the matrix is singular or PM_SOLVE_NOMEM when memory
 * ran out. */
int pm_lsolver_solve(pm_lsolver *s, const double *values, const double *b, double *x);

void pm_lsolver_free(pm_lsolver *s);

#ifdef __cplusplus
}
#endif
#endif
