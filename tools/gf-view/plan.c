/* gf-view --plan (plan.h). */
#include "plan.h"

#include <string.h>

#include "gf/trace.h"
#include "tool.h"

static const scene_material *material_of(const scene *s, const scene_instance *in) {
  static const scene_material plain; /* diffuse, not self */
  return in->material >= 0 && in->material < s->material_count ? &s->materials[in->material]
                                                                : &plain;
}

static int is_glass(const scene_material *m) {
  return m->ior > 0;
}

static int spawns(const scene_material *m) {
  return is_glass(m) || m->mirror > 0;
}

static gf_lookup field_lookup(scene_lookup l) {
  return l == SCENE_LOOKUP_NEAREST ? GF_LOOKUP_NEAREST
         : l == SCENE_LOOKUP_LINEAR ? GF_LOOKUP_LINEAR
                                    : GF_LOOKUP_REFINE;
}

/* Whether a ray leaving instance `from` (a lit or spawning one) can look up
 * instance k: another instance always, itself only when self (or, for
 * glass rays, always: inside its own surface). */
static int sees(const scene *s, int from, int k, int glass_ray) {
  if (k != from)
    return 1;
  return glass_ray || material_of(s, &s->instances[k])->self;
}

static void mark(plan_object *po, plan_reason why, int by) {
  if (po->needed)
    return;
  po->needed = 1;
  po->reason = why;
  po->by_instance = by;
}

void plan_make(const scene *s, scene_plan *plan) {
  memset(plan, 0, sizeof *plan);
  plan->count = s->object_count;
  for (int i = 0; i < s->object_count; i++)
    plan->objects[i].by_instance = -1;
  if (s->lookup == SCENE_LOOKUP_BVH)
    return;
  int shadows = 0;
  for (int l = 0; l < s->light_count; l++)
    shadows |= s->lights[l].shadow;
  /* Reflection first, so that the reason shown is the strongest. */
  for (int pass = 0; pass < 2; pass++)
    for (int r = 0; r < s->instance_count; r++) {
      const scene_material *m = material_of(s, &s->instances[r]);
      int reflects = pass == 0 && s->depth >= 1 && spawns(m);
      int lit = pass == 1 && shadows && !is_glass(m);
      for (int k = 0; k < s->instance_count; k++) {
        plan_object *po = &plan->objects[s->instances[k].object];
        if (reflects && sees(s, r, k, is_glass(m)))
          mark(po, k != r ? PLAN_REFLECTED : is_glass(m) ? PLAN_GLASS : PLAN_SELF, r);
        else if (lit && sees(s, r, k, 0))
          mark(po, PLAN_SHADOW, r);
      }
    }
  double target = gf_target_default_error(field_lookup(s->lookup));
  for (int i = 0; i < s->object_count; i++)
    if (plan->objects[i].needed)
      plan->objects[i].target = target;
}

const char *plan_gfp_name(const scene_object *o) {
  const char *g = o->gfp_given, *slash = strrchr(g, '/');
  return slash ? slash + 1 : g;
}

static const char *reason_text(plan_reason r) {
  switch (r) {
  case PLAN_REFLECTED: return "reflected or refracted by the instance on line";
  case PLAN_SELF: return "self: reflected by its own instance on line";
  case PLAN_GLASS: return "glass: refracted inside its own instance on line";
  case PLAN_SHADOW: return "may shadow the instance on line";
  case PLAN_NOT_NEEDED: break;
  }
  return "";
}

/* Why a field is not needed. */
static const char *idle_text(const scene *s) {
  if (s->lookup == SCENE_LOOKUP_BVH)
    return "lookup bvh traces the meshes";
  if (s->depth < 1)
    return "depth 0, and no shadow ray reaches it: only drawn";
  return "no other mirror or glass instance, not self, no shadows on it: only drawn";
}

void plan_print(FILE *fp, const scene *s, const scene_plan *plan) {
  fprintf(fp, "# plan of %s: lookup %s, depth %d\n", s->path, scene_lookup_name(s->lookup),
          s->depth);
  for (int i = 0; i < plan->count; i++) {
    const plan_object *po = &plan->objects[i];
    const scene_object *o = &s->objects[i];
    if (po->needed)
      fprintf(fp, "object %s %s field %s %.6f %s %d\n", o->name, plan_gfp_name(o),
              scene_lookup_name(s->lookup), po->target, reason_text(po->reason),
              s->instances[po->by_instance].line);
    else
      fprintf(fp, "object %s %s none - - %s\n", o->name, plan_gfp_name(o), idle_text(s));
  }
}

void plan_print_json(FILE *fp, const scene *s, const scene_plan *plan) {
  tool_json j;
  json_begin(&j, fp, 1);
  json_object_begin(&j);
  json_key(&j, "scene");
  json_string(&j, s->path);
  json_key(&j, "lookup");
  json_string(&j, scene_lookup_name(s->lookup));
  json_key(&j, "depth");
  json_int(&j, s->depth);
  json_key(&j, "objects");
  json_array_begin(&j);
  for (int i = 0; i < plan->count; i++) {
    const plan_object *po = &plan->objects[i];
    const scene_object *o = &s->objects[i];
    json_object_begin(&j);
    json_key(&j, "name");
    json_string(&j, o->name);
    json_key(&j, "gfp");
    json_string(&j, o->gfp_given);
    json_key(&j, "line");
    json_int(&j, o->line);
    json_key(&j, "field");
    json_bool(&j, po->needed);
    if (po->needed) {
      json_key(&j, "lookup");
      json_string(&j, scene_lookup_name(s->lookup));
      json_key(&j, "target_error");
      json_double(&j, po->target);
      json_key(&j, "metric");
      json_string(&j, "wrong_fraction");
      json_key(&j, "reason");
      json_string(&j, po->reason == PLAN_REFLECTED ? "reflected"
                      : po->reason == PLAN_SELF    ? "self"
                      : po->reason == PLAN_GLASS   ? "glass"
                                                   : "shadow");
      json_key(&j, "by_line");
      json_int(&j, s->instances[po->by_instance].line);
    } else {
      json_key(&j, "reason");
      json_string(&j, idle_text(s));
    }
    json_object_end(&j);
  }
  json_array_end(&j);
  json_object_end(&j);
  json_end(&j);
}
