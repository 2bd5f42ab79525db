/* tools/gf-view/reference.h - the ground truth for gf-view's GL images: the
 * same scene, camera and shading (formats/scene.md, "Rendering"), ray traced
 * exactly on the CPU through a BVH of each object's ORIGINAL mesh (the
 * object's `mesh` clause), with one ray through each pixel centre. */
#ifndef GF_VIEW_REFERENCE_H
#define GF_VIEW_REFERENCE_H

#include <stdint.h>

#include "gf/status.h"
#include "scene.h"

typedef struct ref_scene ref_scene;

/* Reads every object's mesh and builds its BVH. Fails naming the object when
 * one has no mesh clause or its mesh cannot be read. With use_gimage, traces
 * instead the triangle mesh of each object's geometry image (read from its
 * .gfp, gf_gimage_to_mesh): the surface the fields were built from, so that
 * a comparison measures the lookup's error alone. */
gf_status ref_scene_create(const scene *s, int use_gimage, ref_scene **out, gf_error *err);
void ref_scene_free(ref_scene *r);

/* Triangles in all objects' meshes. */
size_t ref_scene_triangles(const ref_scene *r);

/* Renders width x height pixels into rgba (4 bytes each, top row first; the
 * alpha channel as gl_renderer_draw writes it) with `threads` threads. The
 * result does not depend on the thread count. */
gf_status ref_render(const ref_scene *r, const scene *s, int width, int height, int threads,
                     uint8_t *rgba, gf_error *err);

#endif
