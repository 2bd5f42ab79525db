/* The one reader of formats/mesh-uv.md's seam layout (gf/param.h):
 * gf_param_border_read with and without a tolerance, the seam step L of the
 * runs' ends, and gf_param_seam_pixels_of, the pixel-mate rule gf-gimage's
 * seam copy and gf_param_border_mate_pixel share. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"
#include "gf/param.h"
#include "test_gimage_meshes.h"
#include "test_support.h"

/* Moves every border coordinate 1e-12 into the square (decimal text does
 * this): the exact reader refuses it, a tolerant one reads the same seams. */
static void nudge_border(gf_mesh *m) {
  for (size_t i = 0; i < 2 * m->vertex_count; i++) {
    if (m->uv[i] == 0)
      m->uv[i] = 1e-12;
    else if (m->uv[i] == 1)
      m->uv[i] = 1 - 1e-12;
  }
}

static void tolerance(void) {
  gf_error err = {0};
  gf_mesh *m = gimage_synth_torus(16, 0); /* uv multiples of 1/16: exact */
  gf_param_border *exact = NULL, *b = NULL;
  CHECK_OK(gf_param_border_find(m, &exact, &err), &err);
  if (exact) {
    CHECK_INT(exact->seam_count, 2);
    CHECK_INT(exact->seam_step, 1);
    CHECK_INT(exact->open_edges, 0);
    CHECK(exact->mirrored);
    for (size_t i = 0; i < exact->seam_count; i++)
      CHECK(exact->seams[i].mirrored);
  }
  nudge_border(m);
  CHECK_STATUS(gf_param_border_find(m, &b, &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "off the square's border") != NULL);
  const gf_param_border_options o = {1e-9, 16};
  CHECK_OK(gf_param_border_read(m, &o, &b, &err), &err);
  if (b && exact) {
    CHECK_INT(b->count, exact->count);
    CHECK_INT(b->seam_count, exact->seam_count);
    CHECK_INT(b->seam_step, 1);
    CHECK(b->mirrored);
    for (size_t i = 0; i < b->seam_count && i < exact->seam_count; i++) {
      CHECK_NEAR(b->seams[i].a0, exact->seams[i].a0, 1e-11);
      CHECK_NEAR(b->seams[i].b0, exact->seams[i].b0, 1e-11);
      CHECK_NEAR(b->seams[i].length, exact->seams[i].length, 1e-11);
      CHECK_INT(b->seams[i].edges, exact->seams[i].edges);
    }
  }
  /* gf-gimage reads it through the same reader: L = 1, both seams copied. */
  uint32_t step = 0;
  CHECK_OK(gf_gimage_seam_step(m, &step, &err), &err);
  CHECK_INT(step, 1);
  gf_gimage_options go;
  memset(&go, 0, sizeof go);
  go.size = 33;
  go.threads = 1;
  gf_gimage *g = NULL;
  gf_gimage_report rep;
  CHECK_OK(gf_gimage_build(m, &go, &g, &rep, &err), &err);
  CHECK_INT(rep.seam_segments, 2);
  CHECK_INT(rep.seam_segments_copied, 2);
  CHECK(rep.seam_aligned);
  gf_gimage_free(g);
  gf_param_border_free(b);
  gf_param_border_free(exact);
  /* Bad options. */
  gf_param_border_options bad = {-1, 0};
  CHECK_STATUS(gf_param_border_read(m, &bad, &b, &err), GF_ERR_ARGUMENT);
  gf_mesh_free(m);
}

/* A mesh off the layout (a border vertex inside the square): the reader
 * says why; gf-gimage copies nothing and calls every boundary edge open. */
static void off_layout(void) {
  gf_error err = {0};
  gf_mesh *m = gimage_synth_disk(6);
  gf_param_border *b = NULL;
  CHECK_OK(gf_param_border_find(m, &b, &err), &err);
  size_t boundary = b ? b->count : 0;
  CHECK_INT(boundary, 24);
  CHECK_INT(b ? b->open_edges : 0, 24);
  CHECK_INT(b ? b->seam_step : 0, 1); /* no seams */
  gf_param_border_free(b);
  for (size_t v = 0; v < m->vertex_count; v++)
    if (m->uv[2 * v] == 0 && m->uv[2 * v + 1] > 0.2 && m->uv[2 * v + 1] < 0.8) {
      m->uv[2 * v] = 0.01; /* pulled off the side */
      break;
    }
  CHECK_STATUS(gf_param_border_find(m, &b, &err), GF_ERR_INVALID);
  uint32_t step = 7;
  CHECK_OK(gf_gimage_seam_step(m, &step, &err), &err);
  CHECK_INT(step, 0);
  gf_mesh_free(m);
}

static void pixels(void) {
  gf_error err = {0};
  gf_mesh *m = gimage_synth_sphere(16);
  gf_param_border *b = NULL;
  CHECK_OK(gf_param_border_find(m, &b, &err), &err);
  if (!b) {
    gf_mesh_free(m);
    return;
  }
  CHECK_INT(b->seam_count, 4);
  CHECK_INT(b->seam_step, 2);
  for (size_t i = 0; i < b->seam_count; i++) {
    const gf_param_seam *sm = &b->seams[i];
    gf_param_seam_pixels px;
    /* 32 a multiple of L: every end a pixel, and the border mates agree. */
    CHECK(gf_param_seam_pixels_of(sm, 33, 0, &px));
    CHECK(px.on_grid && px.nodes_on_grid);
    CHECK_NEAR((double)px.first, sm->a0 * 32, 0);
    CHECK_NEAR((double)px.last, (sm->a0 + sm->length) * 32, 0);
    for (long k = px.first; k <= px.last; k++) {
      long kk = k % 128, mk = gf_param_mirror_pixel(px.c, k, 128);
      long mp = gf_param_border_mate_pixel(b, 33, kk);
      /* a node pixel has several mates; inside the run there is one */
      if (k > px.first && k < px.last)
        CHECK_INT(mp, mk);
      CHECK(mp >= 0);
    }
    /* 27 not: the leaves (mid-side) fall between pixels, the mirror still
     * maps pixels onto pixels, the nodes (corners) are pixels. */
    CHECK(gf_param_seam_pixels_of(sm, 28, 0, &px));
    CHECK(!px.on_grid && px.nodes_on_grid);
  }
  for (long k = 0; k < 4 * 27; k++)
    CHECK_INT(gf_param_border_mate_pixel(b, 28, k), -1);
  gf_param_border_free(b);
  gf_mesh_free(m);

  /* Hand-made runs. A = [0.5, 1], B = [1, 1.5]: a leaf at 1. With 3 pixels a
   * side the start 1.5 is off the grid at a node; the mirror is whole. */
  gf_param_seam leaf = {0.5, 1, 0.5, 0, 0, 1, 1};
  gf_param_seam_pixels px;
  CHECK(gf_param_seam_pixels_of(&leaf, 4, 0, &px));
  CHECK(!px.on_grid && !px.nodes_on_grid);
  CHECK_INT(px.first, 2);
  CHECK_INT(px.last, 3);
  CHECK_INT(gf_param_mirror_pixel(px.c, 2, 12), 4);
  CHECK_INT(gf_param_mirror_pixel(px.c, 3, 12), 3); /* the leaf is its own mate */
  /* A = [0.25, 0.5], B = [0.75, 1] with 2 pixels a side: no mirror of pixels. */
  gf_param_seam off = {0.25, 0.75, 0.25, 0, 0, 1, 1};
  CHECK(!gf_param_seam_pixels_of(&off, 3, 0, &px));
  CHECK(gf_param_seam_pixels_of(&off, 5, 0, &px) && px.on_grid);
  CHECK(!gf_param_seam_pixels_of(NULL, 5, 0, &px));
}

int main(void) {
  tolerance();
  off_layout();
  pixels();
  return gf_test_finish("test_seam_reader");
}
