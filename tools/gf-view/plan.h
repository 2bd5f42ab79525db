/* tools/gf-view/plan.h - what a scene needs of its objects (gf-view --plan):
 * per object, whether any ray the renderer traces can look up its field.
 * The GL renderer rasterizes the camera's first hits (the geometry image
 * alone) and looks fields up for the rays those hits spawn (trace.glsl's
 * traceRay skips the instance a ray leaves unless its material is self, and
 * a ray inside glass sees only that glass). So the field of object O is
 * needed when
 *  - reflection: depth >= 1 and some instance R is a mirror or glass, and O
 *    has an instance other than R, or R itself is O's and self or glass
 *    (a refracted ray travels inside R's own surface);
 *  - shadows: some light casts shadows, and O has an instance other than
 *    some lit (not glass) instance, or a self one;
 * and never with lookup bvh (the meshes are traced). A field not needed is
 * neither loaded nor uploaded, and its .gfp may have none (gf-pack without
 * a field); the pictures are the same (tests/plan.cmake). */
#ifndef GF_VIEW_PLAN_H
#define GF_VIEW_PLAN_H

#include <stdio.h>

#include "scene.h"

typedef enum plan_reason {
  PLAN_NOT_NEEDED = 0,
  PLAN_REFLECTED, /* by another mirror or glass instance */
  PLAN_SELF,      /* its own self material */
  PLAN_GLASS,     /* its own glass: the rays inside it */
  PLAN_SHADOW     /* it may block a light's shadow ray */
} plan_reason;

typedef struct plan_object {
  int needed;
  plan_reason reason;
  int by_instance;  /* the instance whose rays look it up (index), or -1 */
  double target;    /* gf-field --target-error for the scene's lookup */
} plan_object;

typedef struct scene_plan {
  int count;
  plan_object objects[SCENE_MAX_OBJECTS];
} scene_plan;

void plan_make(const scene *s, scene_plan *plan);

/* "bowl.gfp" of "out/bowl.gfp": the name the Makefile builds it under. */
const char *plan_gfp_name(const scene_object *o);

/* The text form, one line per object, whitespace-separated words (the
 * Makefile reads them):
 *   object NAME GFP field LOOKUP TARGET  why...
 *   object NAME GFP none  -      -       why...
 * after a '#' line naming the scene, its lookup and depth. */
void plan_print(FILE *fp, const scene *s, const scene_plan *plan);
/* The JSON form (--plan --json). */
void plan_print_json(FILE *fp, const scene *s, const scene_plan *plan);

#endif
