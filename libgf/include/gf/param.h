/* gf/param.h - cut a manifold mesh into one disk and map it onto the unit
 * square: the first stage of a geometry image (Gu, Gortler and Hoppe 2002).
 *
 * gf_param_build() takes any single-component, manifold, consistently oriented
 * triangle mesh (a disk, a closed surface of any genus, a surface with any
 * number of boundary loops), cuts it into one topological disk, lays the
 * disk's border out on the square's border and solves for the interior with
 * the chosen method. The output is a new gf_mesh:
 *   - every vertex has uv in [0,1]^2, and every uv coordinate is a multiple of
 *     2^-24 (exact in float and double, so that files round-trip exactly);
 *   - it is one disk: one boundary loop, Euler characteristic 1;
 *   - seam vertices are duplicated, one copy per side of the cut; every copy
 *     carries the position of its input vertex, bit for bit;
 *   - no uv triangle is flipped or has zero area (checked exactly);
 *   - each cut edge appears twice on the border, laid out so that the two
 *     sides correspond exactly (the seam contract of formats/mesh-uv.md,
 *     which gf_param_border_find() reads back).
 * Vertices may be added only by splitting edges at their midpoints (a split
 * of an interior edge whose ends lie on one side of the square, which would
 * otherwise get zero uv area); gf_param_report.split_edges counts them.
 *
 * Thread safety: every function is reentrant; nothing global is modified.
 */
#ifndef GF_PARAM_H
#define GF_PARAM_H

#include <stddef.h>
#include <stdint.h>

#include "gf/mesh.h"
#include "gf/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The fixed-point grid of every output uv coordinate: 2^GF_PARAM_UV_BITS steps
 * per unit. */
#define GF_PARAM_UV_BITS 24

typedef enum gf_param_method {
  GF_PARAM_METHOD_DEFAULT = 0, /* GF_PARAM_STRETCH (chosen by measurement, see
                                  formats/mesh-uv.md) */
  GF_PARAM_CONFORMAL,          /* CGAL discrete conformal map (cotangent weights,
                                  Eck et al. 1995 / Desbrun et al. 2002) */
  GF_PARAM_MEAN_VALUE,         /* CGAL mean value coordinates (Floater 2003):
                                  bijective onto the square by construction */
  GF_PARAM_TUTTE,              /* CGAL barycentric mapping (Tutte 1963, uniform
                                  weights): bijective by construction */
  GF_PARAM_AUTHALIC,           /* CGAL discrete authalic map (Desbrun et al. 2002) */
  GF_PARAM_ITERATIVE_AUTHALIC, /* CGAL iterative authalic map (Jain et al.,
                                  area balancing by iterated reweighting) */
  GF_PARAM_LSCM,               /* CGAL least squares conformal map (Levy et al.
                                  2002) with the square border fixed */
  GF_PARAM_STRETCH,            /* gf: stretch-minimizing reweighting of positive
                                  symmetric weights (Yoshizawa, Belyaev and Seidel
                                  2004) measured by the L2 stretch of Sander et
                                  al. 2001: area balancing, bijective */
  GF_PARAM_METHOD_COUNT
} gf_param_method;

/* "conformal", "mean-value", "tutte", "authalic", "iterative-authalic",
 * "lscm", "stretch"; "default" for GF_PARAM_METHOD_DEFAULT. */
GF_API const char *gf_param_method_name(gf_param_method method);

/* Parses a name as printed by gf_param_method_name(); sets *ok to 0 (and
 * returns GF_PARAM_METHOD_DEFAULT) for an unknown name. */
GF_API gf_param_method gf_param_method_from_name(const char *name, int *ok);

/* How the four corners of the square are chosen when the input is a disk
 * (one boundary loop, nothing cut). Cut surfaces always use the seam-aware
 * rule of formats/mesh-uv.md. */
typedef enum gf_param_corner_rule {
  GF_PARAM_CORNERS_AUTO = 0, /* SALIENT when four salient vertices exist, else LENGTH */
  GF_PARAM_CORNERS_LENGTH,   /* evenly by boundary length, from the sharpest vertex */
  GF_PARAM_CORNERS_SALIENT   /* the four sharpest boundary vertices (turning >= 30
                                degrees, at least 1/8 of the boundary apart);
                                falls back to LENGTH when fewer qualify */
} gf_param_corner_rule;

/* Options; all zero means the defaults. */
typedef struct gf_param_options {
  gf_param_method method;           /* 0: GF_PARAM_METHOD_DEFAULT */
  gf_param_corner_rule corner_rule; /* 0: AUTO */
  int keep_largest;                 /* nonzero: parameterize the largest component (most faces;
                                       ties: the one with the lowest face index) instead of
                                       failing on several components */
  int fixed_corners;                /* nonzero: corner_vertices names the corners (disks only) */
  uint32_t corner_vertices[4];      /* input vertex indices, counter-clockwise along the
                                 boundary; the first lands on uv (0,0) */
  unsigned seam_step;               /* L, the seam step (formats/mesh-uv.md): seam endpoints on
                                       multiples of 1/L, a power of two in [4,1024];
                                       0: 32. Raised automatically when the cut has more
                                       pieces than L per side allows (the report says so). */
  int iterations;          /* iterative methods (stretch, iterative authalic); 0: default */
  int augment;             /* cut augmentation (Gu et al. 2002): at most this many paths
                              from the most compressed point to the cut; 0: the default
                              (see formats/mesh-uv.md), negative: none */
  int no_fallback;         /* nonzero: fail (GF_ERR_NUMERIC) rather than fall back
                              to the mean value map when the method flips triangles */
  int threads;             /* 0: all cores; 1: only the calling thread. With 2 or more, the
                              stretch map of the unaugmented cut runs on a second thread
                              during cut augmentation. The output never depends on it. */
  gf_progress_fn progress; /* may be NULL */
  void *progress_user;
} gf_param_options;

/* Quality of a uv map (gf_param_measure). Distortions are over the faces with
 * non-zero 3D area and non-zero uv area; means are weighted by 3D area. */
typedef struct gf_param_quality {
  size_t faces;                /* faces with valid indices */
  size_t flipped_triangles;    /* negative uv orientation (exact predicate) */
  size_t degenerate_triangles; /* zero uv area (exact predicate) */
  size_t degenerate_3d;        /* zero 3D area: left out of the distortions */
  int has_uv;                  /* the mesh has uv */
  int uv_in_unit_square;       /* every uv of a referenced vertex is in [0,1]^2 */
  double uv_min[2], uv_max[2]; /* over referenced vertices */
  double qc_mean, qc_max;      /* quasi-conformal ratio sigma1/sigma2 >= 1 of the
                                  Jacobian of the map, per triangle */
  double area_mean, area_max;  /* area distortion max(r, 1/r) >= 1 per triangle, with
                                  r = (uv area / total uv area) / (3D area / total 3D area) */
  double stretch_l2;           /* L2 stretch of the map uv -> surface (Sander et al.
                                  2001, eq. 3), normalized so that 1 is isometric
                                  up to a global scale */
  double stretch_max;          /* largest per-triangle L-infinity stretch, same scaling */
} gf_param_quality;

/* Measures flips, degenerate triangles and distortion of any mesh with uv
 * (the uv need not come from gf_param_build). A mesh without uv gives has_uv = 0
 * and zero counts; faces with out-of-range indices are skipped. The flip test
 * is exact (an exact orientation predicate on the double uv). Never fails on
 * a well-formed struct; err is for NULL arguments. */
GF_API gf_status gf_param_measure(const gf_mesh *mesh, gf_param_quality *quality, gf_error *err);

/* What gf_param_build did. Counts refer to the component that was used. */
typedef struct gf_param_report {
  size_t input_vertices, input_faces; /* as given */
  size_t input_components;            /* connected through shared vertices */
  size_t vertices, faces;             /* of the component parameterized */
  long euler;                         /* V - E + F of that component */
  long genus;
  size_t boundary_loops;      /* before cutting */
  size_t cut_edges;           /* interior edges cut open */
  int augmentations;          /* paths added by cut augmentation */
  double cut_length;          /* their total 3D length */
  double cut_length_relative; /* cut_length / bounding-box diagonal */
  size_t seam_pairs;          /* mated pairs of border runs (formats/mesh-uv.md) */
  unsigned seam_step;         /* the seam step L actually used */
  size_t split_edges;                 /* edges split at their midpoint (a midpoint on the
                                         cut has two copies, like any seam vertex) */
  size_t output_vertices, output_faces;
  gf_param_method method;      /* requested (never DEFAULT: resolved) */
  gf_param_method method_used; /* what produced the output */
  int fallback;                /* 1 when method_used != method */
  size_t method_flips;         /* flipped or zero-area uv triangles the
                                  requested method left (0 when no fallback) */
  int iterations;              /* iterations run by an iterative method */
  gf_param_quality quality;    /* of the output */
  double seconds_prepare;      /* validation, components, halfedges */
  double seconds_cut;          /* cut graph and disk */
  double seconds_layout;       /* border layout */
  double seconds_solve;        /* linear solves (and reweighting) */
  double seconds_check;        /* rounding, exact checks, measurements */
  double seconds;              /* all of gf_param_build */
} gf_param_report;

/* Parameterizes `in` onto the unit square (see the top of this file).
 *
 * in must have finite positions, valid indices, no face using a vertex twice,
 * no zero-area face (area <= 1e-12 * bounding-box diagonal^2), be manifold and
 * consistently oriented, and have one connected component (or keep_largest).
 * Violations fail with GF_ERR_INVALID and a message naming the count and the
 * first offending element; uv, normals and colors of `in` are ignored except
 * that normals and colors are carried to the output.
 *
 * *out receives the new mesh (free with gf_mesh_free). When source_vertex is
 * non-NULL it receives a malloc'd array (free with gf_free) of
 * out->vertex_count entries: the input vertex each output vertex copies, or
 * UINT32_MAX for a vertex inserted at an edge midpoint. report may be NULL.
 * Deterministic: the same input and options give the same output on any
 * machine with IEEE doubles, whatever options->threads is. */
GF_API gf_status gf_param_build(const gf_mesh *in, const gf_param_options *options, gf_mesh **out,
                                uint32_t **source_vertex, gf_param_report *report, gf_error *err);

/* ---- The seam contract, read back (formats/mesh-uv.md) ------------------ */

/* A mated pair of border runs: run A covers perimeter coordinates
 * [a0, a0 + length], run B covers [b0, b0 + length], both counter-clockwise,
 * and the surface point at sigma_A = a0 + x is the point at
 * sigma_B = b0 + length - x. Coordinates are taken modulo 4. */
typedef struct gf_param_seam {
  double a0, b0, length;
  size_t a_first, b_first; /* index in gf_param_border.vertices of each run's first vertex */
  size_t edges;            /* border edges in each run */
  int mirrored;            /* 1 when run B has run A's sigma-length and every vertex of B
                              sits at the mirrored sigma of its copy on A (within the
                              reader's tolerance: exactly, for gf_param_border_find) */
} gf_param_seam;

typedef struct gf_param_border {
  size_t count;       /* border vertices (= border edges) */
  uint32_t *vertices; /* count vertex indices, counter-clockwise, starting at the
                         vertex with the smallest sigma */
  double *sigma;      /* count perimeter coordinates in [0,4): (u,0) -> u,
                         (1,v) -> 1+v, (u,1) -> 3-u, (0,v) -> 4-v */
  size_t seam_count;
  gf_param_seam *seams; /* seam_count pairs, ordered by a0; a0 < b0 */
  size_t open_edges;    /* border edges with no mate: the input's own boundary */
  unsigned seam_step;   /* the seam step L: the smallest power of two such that every
                           end of every run (a0, a0 + length, b0, b0 + length) is a
                           multiple of 1/L; 1 when no seams, 0 when some end is a
                           multiple of no 1/L with L <= 2^max_step_log2 (of the
                           reader's options; 2^24 for gf_param_border_find) */
  int mirrored;         /* 1 when every seam is (always, for gf_param_build output) */
} gf_param_border;

/* The perimeter coordinate of a uv on the square's border (formats/mesh-uv.md
 * section 3): (u,0) -> u, (1,v) -> 1+v, (u,1) -> 3-u, (0,v) -> 4-v, in [0,4).
 * A coordinate within `tolerance` of a side counts as on it: 0 reads the
 * contract exactly (gf_param_border_find), gf-gimage allows 1e-9 for uv that
 * went through decimal text. Returns 0 (and leaves *sigma) when uv is off the
 * border or outside the square by more than the tolerance. The one reader of
 * the layout, shared by param and gimage. */
GF_API int gf_param_border_sigma(double u, double v, double tolerance, double *sigma);

/* The seam step of one perimeter coordinate x (taken modulo 4): the smallest
 * power of two L <= 2^max_log2 such that x * L is within tolerance * L of a
 * whole number; 0 when there is none. The seam step of a border is the
 * largest over its seams' ends (gf_param_border.seam_step,
 * gf_gimage_report.seam_step). */
GF_API unsigned gf_param_seam_step_of(double x, double tolerance, int max_log2);

/* Finds the border loop of a mesh with uv on the unit square and the mated
 * runs of its seams: a border edge p->q is mated with the border edge q'->p'
 * whose vertices carry bitwise the same positions as q and p. Fails with
 * GF_ERR_INVALID when the mesh has no uv, has no border, its border is not
 * one loop running counter-clockwise once around the square, a border vertex
 * is off the square's border, or mates are ambiguous or not mutual. Free the
 * result with gf_param_border_free(). Safe on untrusted input. Reads the
 * contract exactly (gf_param_border_read with zero options). */
GF_API gf_status gf_param_border_find(const gf_mesh *mesh, gf_param_border **out, gf_error *err);

/* How gf_param_border_read() reads a border; all zero reads the contract
 * exactly, as gf_param_border_find() does. */
typedef struct gf_param_border_options {
  double tolerance;  /* a uv within this of a side of the square is on it
                        (gf_param_border_sigma), a run end within tolerance * L of a
                        multiple of 1/L is on that grid (gf_param_seam_step_of), and
                        mirrored sigma may differ by this much. gf-gimage uses 1e-9,
                        for uv that went through decimal text */
  int max_step_log2; /* the finest seam step looked for is 2^max_step_log2 (0: 2^24,
                        GF_PARAM_UV_BITS); gf-gimage uses 16 */
} gf_param_border_options;

/* gf_param_border_find() with a tolerance: the one reader of the seam layout
 * of formats/mesh-uv.md, for gf-param's check of its own output and for
 * gf-gimage's seam copy. options may be NULL (exact). */
GF_API gf_status gf_param_border_read(const gf_mesh *mesh, const gf_param_border_options *options,
                                      gf_param_border **out, gf_error *err);

GF_API void gf_param_border_free(gf_param_border *border);

/* Pixel mates under the seam contract, on a border of per = 4 (size - 1)
 * pixels: a pixel k on one copy of a seam and its mate on the other always
 * sum to c = a + b + length modulo per (a, b: the copies' first pixels,
 * length in pixels), since the copies are mirrored. Returns (c - k) mod per
 * in [0, per). */
GF_API long gf_param_mirror_pixel(long c, long k, long per);

/* Where a seam falls on the border of a size x size geometry image (border
 * pixel k at sigma k / (size - 1), per = 4 (size - 1) pixels). */
typedef struct gf_param_seam_pixels {
  long first, last; /* the pixels of run A: first..last (either may pass per: take
                       them modulo per); none when last < first */
  long c;           /* pixel k of run A mirrors to gf_param_mirror_pixel(c, k, per)
                       on run B */
  int on_grid;      /* 1 when both runs' ends are pixels */
  int nodes_on_grid; /* 1 when every end at a node of the cut is a pixel (an end at a
                        leaf, where the runs fold onto each other, need not be) */
} gf_param_seam_pixels;

/* Fills *px for one seam, with pixel coordinates read within tolerance (in
 * pixels: 0 exactly). Returns 1 when run A's pixels mirror onto pixels of run
 * B (c whole), which holds even where the ends are off the pixel grid, and 0
 * when they do not (then nothing pairs). The one rule for pixel mates:
 * gf_param_border_mate_pixel and gf-gimage's seam copy use it. */
GF_API int gf_param_seam_pixels_of(const gf_param_seam *seam, uint32_t size, double tolerance,
                                   gf_param_seam_pixels *px);

/* The mate of border pixel k (0 <= k < 4 * (size - 1), perimeter coordinate
 * k / (size - 1)) of a size x size geometry image, or -1 when that pixel lies
 * on no seam (an original boundary) or on a seam whose endpoints are not on
 * the pixel grid (size - 1 not a multiple of border->seam_step): exactly, by
 * gf_param_seam_pixels_of. A pixel at a seam endpoint (a cut-graph node) has
 * several mates: this returns the one of the first seam (in border->seams
 * order) that covers it. The image-side table of the same mates, for readers
 * that have only the image, is gf_gimage_border_mates() (gf/gimage.h). */
GF_API long gf_param_border_mate_pixel(const gf_param_border *border, uint32_t size, long k);

#ifdef __cplusplus
}
#endif
#endif
