/* The scene parser: formats/scene.md, line by line. Every statement is a
 * keyword followed by clauses (a word and its fixed number of values), so a
 * line is parsed by one table-free loop per statement and every clause can be
 * given in any order. */
#include "scene.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"

#define MAX_TOKENS 64

const char *scene_lookup_name(scene_lookup mode) {
  switch (mode) {
  case SCENE_LOOKUP_NEAREST: return "nearest";
  case SCENE_LOOKUP_LINEAR: return "linear";
  case SCENE_LOOKUP_REFINE: return "refine";
  case SCENE_LOOKUP_BVH: return "bvh";
  }
  return "?";
}

int scene_lookup_parse(const char *name, scene_lookup *mode) {
  for (int m = 0; m <= 3; m++)
    if (strcmp(name, scene_lookup_name((scene_lookup)m)) == 0) {
      *mode = (scene_lookup)m;
      return 0;
    }
  return -1;
}

typedef struct parser {
  const char *path;
  int line;
  gf_error *err;
  char *tok[MAX_TOKENS];
  int ntok;
  int pos;        /* next token */
  char *base_dir; /* folder of the scene file, with a trailing '/', or "" */
} parser;

static gf_status fail(parser *p, const char *fmt, const char *a, const char *b) {
  char what[512];
  snprintf(what, sizeof what, fmt, a ? a : "", b ? b : "");
  return gf_error_set(p->err, GF_ERR_FORMAT, "%s:%d: %s", p->path, p->line, what);
}

/* Splits a line in place into words; "double quoted" words may hold spaces. */
static gf_status tokenize(parser *p, char *s) {
  p->ntok = 0;
  p->pos = 0;
  for (;;) {
    while (*s == ' ' || *s == '\t' || *s == '\r')
      s++;
    if (*s == '\0' || *s == '#')
      return GF_OK;
    if (p->ntok == MAX_TOKENS)
      return fail(p, "more than 64 words on a line", NULL, NULL);
    if (*s == '"') {
      char *end = strchr(s + 1, '"');
      if (!end)
        return fail(p, "unterminated quoted word", NULL, NULL);
      *end = '\0';
      p->tok[p->ntok++] = s + 1;
      s = end + 1;
      if (*s != '\0' && *s != ' ' && *s != '\t' && *s != '\r')
        return fail(p, "a quoted word must be followed by a space", NULL, NULL);
      continue;
    }
    p->tok[p->ntok++] = s;
    while (*s && *s != ' ' && *s != '\t' && *s != '\r') {
      if ((unsigned char)*s < 0x20)
        return fail(p, "control character in the line", NULL, NULL);
      s++;
    }
    if (*s)
      *s++ = '\0';
  }
}

static int more(const parser *p) {
  return p->pos < p->ntok;
}

static gf_status number(parser *p, const char *clause, double lo, double hi, double *out) {
  *out = 0;
  if (!more(p))
    return fail(p, "'%s' needs more numbers", clause, NULL);
  const char *t = p->tok[p->pos++];
  char *end;
  errno = 0;
  double v = strtod(t, &end);
  if (end == t || *end != '\0' || errno == ERANGE || !isfinite(v))
    return fail(p, "'%s': '%s' is not a finite number", clause, t);
  if (!(v >= lo && v <= hi)) {
    char range[128];
    snprintf(range, sizeof range, "'%s' must be in [%g, %g]", clause, lo, hi);
    return fail(p, "%s, not %s", range, t);
  }
  *out = v;
  return GF_OK;
}

static gf_status vec3d(parser *p, const char *clause, double lo, double hi, double v[3]) {
  for (int i = 0; i < 3; i++) {
    gf_status s = number(p, clause, lo, hi, &v[i]);
    if (s)
      return s;
  }
  return GF_OK;
}

static gf_status vec3f(parser *p, const char *clause, double lo, double hi, float v[3]) {
  double d[3];
  gf_status s = vec3d(p, clause, lo, hi, d);
  for (int i = 0; i < 3 && !s; i++)
    v[i] = (float)d[i];
  return s;
}

static gf_status word(parser *p, const char *clause, const char **out) {
  *out = "";
  if (!more(p))
    return fail(p, "'%s' needs a value", clause, NULL);
  *out = p->tok[p->pos++];
  return GF_OK;
}

static gf_status name_of(parser *p, const char *what, const char *t, char dst[SCENE_MAX_NAME + 1]) {
  size_t n = strlen(t);
  if (n == 0 || n > SCENE_MAX_NAME)
    return fail(p, "%s name '%s' must have 1 to 63 characters", what, t);
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)t[i];
    if (!(isalnum(c) || c == '_' || c == '-' || c == '.'))
      return fail(p, "%s name '%s' may hold only letters, digits, '_', '-' and '.'", what, t);
  }
  memcpy(dst, t, n + 1);
  return GF_OK;
}

static char *resolve(parser *p, const char *rel) {
  size_t nb = rel[0] == '/' ? 0 : strlen(p->base_dir), nr = strlen(rel);
  char *s = malloc(nb + nr + 1);
  if (!s)
    return NULL;
  memcpy(s, p->base_dir, nb);
  memcpy(s + nb, rel, nr + 1);
  return s;
}

static double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

void scene_instance_rotate(scene_instance *inst, const double axis[3], double degrees) {
  double len = sqrt(dot3(axis, axis));
  if (!(len > 0))
    return;
  double x = axis[0] / len, y = axis[1] / len, z = axis[2] / len;
  double a = degrees * (3.14159265358979323846 / 180.0), c = cos(a), s = sin(a), t = 1 - c;
  /* Rodrigues' rotation matrix. */
  double r[9] = {t * x * x + c,     t * x * y - s * z, t * x * z + s * y,
                 t * x * y + s * z, t * y * y + c,     t * y * z - s * x,
                 t * x * z - s * y, t * y * z + s * x, t * z * z + c};
  double out[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      out[3 * i + j] = r[3 * i] * inst->rotate[j] + r[3 * i + 1] * inst->rotate[3 + j] +
                       r[3 * i + 2] * inst->rotate[6 + j];
  memcpy(inst->rotate, out, sizeof out);
}

void scene_instance_matrix(const scene_instance *inst, double m[12]) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++)
      m[4 * i + j] = inst->rotate[3 * i + j] * inst->scale;
    m[4 * i + 3] = inst->translate[i];
  }
}

void scene_instance_inverse(const scene_instance *inst, double m[12]) {
  /* (T R S)^-1 = S^-1 R^T T^-1, R orthonormal. */
  double k = 1.0 / inst->scale;
  for (int i = 0; i < 3; i++) {
    double t = 0;
    for (int j = 0; j < 3; j++) {
      m[4 * i + j] = inst->rotate[3 * j + i] * k;
      t += m[4 * i + j] * inst->translate[j];
    }
    m[4 * i + 3] = -t;
  }
}

static double dist3(const double a[3], const double b[3]) {
  double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return sqrt(dot3(d, d));
}

static void normalize3(double v[3]) {
  double l = sqrt(dot3(v, v));
  if (l > 0)
    for (int i = 0; i < 3; i++)
      v[i] /= l;
}

double scene_epsilon(const scene *s) {
  return s->epsilon > 0 ? s->epsilon : 1e-4 * dist3(s->camera.eye, s->camera.target);
}

void scene_camera_planes(const scene *s, double *near_plane, double *far_plane) {
  double d = dist3(s->camera.eye, s->camera.target);
  *near_plane = s->camera.near > 0 ? s->camera.near : 0.01 * d;
  *far_plane = s->camera.far > 0 ? s->camera.far : 100 * d;
  if (!(*far_plane > *near_plane))
    *far_plane = *near_plane * 1e4;
}

void scene_camera_frame(const scene *s, double right[3], double up[3], double forward[3]) {
  const scene_camera *c = &s->camera;
  for (int i = 0; i < 3; i++)
    forward[i] = c->target[i] - c->eye[i];
  normalize3(forward);
  cross3(forward, c->up, right);
  normalize3(right);
  cross3(right, forward, up);
}

void scene_camera_ray(const scene *s, int width, int height, int px, int py, double dir[3]) {
  double r[3], u[3], f[3];
  scene_camera_frame(s, r, u, f);
  double th = tan(s->camera.fov * (3.14159265358979323846 / 360.0));
  double x = (2.0 * (px + 0.5) / width - 1.0) * th * ((double)width / height);
  double y = (1.0 - 2.0 * (py + 0.5) / height) * th;
  for (int i = 0; i < 3; i++)
    dir[i] = f[i] + x * r[i] + y * u[i];
  normalize3(dir);
}

void scene_camera_matrices(const scene *s, double aspect, float view[16], float proj[16]) {
  double r[3], u[3], f[3], n, fa;
  const double *e = s->camera.eye;
  scene_camera_frame(s, r, u, f);
  scene_camera_planes(s, &n, &fa);
  double v[16] = {r[0], u[0], -f[0], 0, r[1],        u[1],        -f[1],      0,
                  r[2], u[2], -f[2], 0, -dot3(r, e), -dot3(u, e), dot3(f, e), 1};
  double fy = 1.0 / tan(s->camera.fov * (3.14159265358979323846 / 360.0));
  double p[16] = {fy / aspect,           0, 0, 0, 0, fy, 0, 0, 0, 0, (fa + n) / (n - fa), -1, 0, 0,
                  2 * fa * n / (n - fa), 0};
  for (int i = 0; i < 16; i++)
    view[i] = (float)v[i], proj[i] = (float)p[i];
}

unsigned char scene_srgb8(double c) {
  c = c > 0 ? (c < 1 ? c : 1) : 0;
  double e = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
  return (unsigned char)floor(e * 255.0 + 0.5);
}

static int find_material(const scene *s, const char *name) {
  for (int i = 0; i < s->material_count; i++)
    if (strcmp(s->materials[i].name, name) == 0)
      return i;
  return -1;
}

static int find_object(const scene *s, const char *name) {
  for (int i = 0; i < s->object_count; i++)
    if (strcmp(s->objects[i].name, name) == 0)
      return i;
  return -1;
}

static gf_status parse_camera(parser *p, scene *s, int *have_camera) {
  scene_camera *c = &s->camera;
  int have_eye = 0, have_target = 0;
  gf_status st = GF_OK;
  while (more(p) && !st) {
    const char *k = p->tok[p->pos++];
    if (strcmp(k, "eye") == 0)
      st = vec3d(p, k, -1e30, 1e30, c->eye), have_eye = 1;
    else if (strcmp(k, "target") == 0)
      st = vec3d(p, k, -1e30, 1e30, c->target), have_target = 1;
    else if (strcmp(k, "up") == 0)
      st = vec3d(p, k, -1e30, 1e30, c->up);
    else if (strcmp(k, "fov") == 0)
      st = number(p, k, 1e-3, 179.0, &c->fov);
    else if (strcmp(k, "near") == 0)
      st = number(p, k, 1e-30, 1e30, &c->near);
    else if (strcmp(k, "far") == 0)
      st = number(p, k, 1e-30, 1e30, &c->far);
    else
      return fail(p, "camera: unknown clause '%s' (eye, target, up, fov, near, far)", k, NULL);
  }
  if (st)
    return st;
  if (!have_eye || !have_target)
    return fail(p, "camera needs 'eye X Y Z' and 'target X Y Z'", NULL, NULL);
  double d[3] = {c->target[0] - c->eye[0], c->target[1] - c->eye[1], c->target[2] - c->eye[2]};
  double x[3];
  cross3(d, c->up, x);
  if (!(dot3(d, d) > 0))
    return fail(p, "camera: eye and target are the same point", NULL, NULL);
  if (!(dot3(x, x) > 1e-12 * dot3(d, d) * dot3(c->up, c->up)))
    return fail(p, "camera: 'up' must not be parallel to the view direction", NULL, NULL);
  if (c->near > 0 && c->far > 0 && !(c->far > c->near))
    return fail(p, "camera: 'far' must be greater than 'near'", NULL, NULL);
  *have_camera = 1;
  return GF_OK;
}

/* A material before its clauses, and the "default" one: plain grey diffuse. */
static void material_defaults(scene_material *m) {
  memset(m, 0, sizeof *m);
  for (int i = 0; i < 3; i++) {
    m->diffuse[i] = 0.8f;
    m->tint[i] = 1.0f;
    m->metal[i] = 1.0f;
    m->checker[i] = 0.2f;
  }
  m->shininess = 64.0f;
  m->tex_scale = 1.0f;
  m->image = -1;
}

/* The index of image file `rel` (resolved against the scene's folder) in
 * s->images, added when new. */
static gf_status image_ref(parser *p, scene *s, const char *rel, int *index) {
  if (!*rel)
    return fail(p, "empty image path", NULL, NULL);
  char *path = resolve(p, rel);
  if (!path)
    return gf_error_set(p->err, GF_ERR_NOMEM, "%s: out of memory", p->path);
  for (int i = 0; i < s->image_count; i++)
    if (strcmp(s->images[i].path, path) == 0) {
      free(path);
      *index = i;
      return GF_OK;
    }
  if (s->image_count == SCENE_MAX_IMAGES) {
    free(path);
    return fail(p, "more than 8 image files", NULL, NULL);
  }
  scene_image *im = &s->images[s->image_count];
  memset(im, 0, sizeof *im);
  im->path = path;
  im->line = p->line;
  *index = s->image_count++;
  return GF_OK;
}

static gf_status parse_material(parser *p, scene *s) {
  if (s->material_count == SCENE_MAX_MATERIALS)
    return fail(p, "more than 32 materials", NULL, NULL);
  scene_material m;
  material_defaults(&m);
  const char *n;
  gf_status st = word(p, "material", &n);
  if (!st)
    st = name_of(p, "material", n, m.name);
  if (st)
    return st;
  if (find_material(s, m.name) >= 0)
    return fail(p, "material '%s' is defined twice", m.name, NULL);
  while (more(p) && !st) {
    const char *k = p->tok[p->pos++];
    double v;
    if (strcmp(k, "diffuse") == 0)
      st = vec3f(p, k, 0, 1, m.diffuse);
    else if (strcmp(k, "colormap") == 0)
      m.colormap = 1;
    else if (strcmp(k, "mirror") == 0) {
      st = number(p, k, 0, 1, &v);
      m.mirror = (float)v;
    } else if (strcmp(k, "glass") == 0) {
      st = number(p, k, 1.0, 4.0, &v);
      m.ior = (float)v;
    } else if (strcmp(k, "tint") == 0)
      st = vec3f(p, k, 0, 1, m.tint);
    else if (strcmp(k, "self") == 0)
      m.self = 1;
    else if (strcmp(k, "metal") == 0)
      st = vec3f(p, k, 0, 1, m.metal);
    else if (strcmp(k, "specular") == 0) {
      st = number(p, k, 0, 100, &v);
      m.specular = (float)v;
    } else if (strcmp(k, "shininess") == 0) {
      st = number(p, k, 1, 10000, &v);
      m.shininess = (float)v;
    } else if (strcmp(k, "checker") == 0) {
      if (m.texture)
        return fail(p, "material: give one of 'checker' and 'image'", NULL, NULL);
      st = vec3f(p, k, 0, 1, m.checker);
      m.texture = SCENE_TEXTURE_CHECKER;
    } else if (strcmp(k, "image") == 0) {
      const char *path;
      if (m.texture)
        return fail(p, "material: give one of 'checker' and 'image'", NULL, NULL);
      st = word(p, k, &path);
      if (!st)
        st = image_ref(p, s, path, &m.image);
      m.texture = SCENE_TEXTURE_IMAGE;
    } else if (strcmp(k, "tile") == 0) {
      st = number(p, k, 1e-6, 1e6, &v);
      m.tex_scale = (float)v;
    } else
      return fail(p,
                  "material: unknown clause '%s' (diffuse, colormap, mirror, glass, tint, self, "
                  "metal, specular, shininess, checker, image, tile)",
                  k, NULL);
  }
  if (st)
    return st;
  s->materials[s->material_count++] = m;
  return GF_OK;
}

static gf_status parse_object(parser *p, scene *s) {
  if (s->object_count == SCENE_MAX_OBJECTS)
    return fail(p, "more than 16 objects", NULL, NULL);
  scene_object *o = &s->objects[s->object_count];
  memset(o, 0, sizeof *o);
  o->line = p->line;
  const char *n;
  gf_status st = word(p, "object", &n);
  if (!st)
    st = name_of(p, "object", n, o->name);
  if (st)
    return st;
  if (find_object(s, o->name) >= 0)
    return fail(p, "object '%s' is defined twice", o->name, NULL);
  s->object_count++; /* counted now, so that scene_free releases the paths on failure */
  while (more(p) && !st) {
    const char *k = p->tok[p->pos++], *v;
    int is_gfp = strcmp(k, "gfp") == 0;
    char **dst = is_gfp ? &o->gfp_given : strcmp(k, "mesh") == 0 ? &o->mesh : NULL;
    if (!dst)
      return fail(p, "object: unknown clause '%s' (gfp, mesh)", k, NULL);
    if (*dst)
      return fail(p, "object: '%s' given twice", k, NULL);
    st = word(p, k, &v);
    if (st)
      return st;
    if (!*v)
      return fail(p, "object: empty path", NULL, NULL);
    if (is_gfp) {
      *dst = malloc(strlen(v) + 1);
      if (*dst)
        strcpy(*dst, v);
    } else {
      *dst = resolve(p, v);
    }
    if (!*dst)
      return gf_error_set(p->err, GF_ERR_NOMEM, "%s: out of memory", p->path);
  }
  if (st)
    return st;
  if (!o->gfp_given)
    return fail(p, "object '%s' needs 'gfp PATH'", o->name, NULL);
  return GF_OK;
}

static gf_status parse_instance(parser *p, scene *s) {
  if (s->instance_count == SCENE_MAX_INSTANCES)
    return fail(p, "more than 32 instances", NULL, NULL);
  scene_instance in;
  memset(&in, 0, sizeof in);
  in.rotate[0] = in.rotate[4] = in.rotate[8] = 1;
  in.scale = 1;
  in.material = -1;
  in.line = p->line;
  const char *n;
  gf_status st = word(p, "instance", &n);
  if (st)
    return st;
  in.object = find_object(s, n);
  if (in.object < 0)
    return fail(p, "instance: no object named '%s' defined before", n, NULL);
  while (more(p) && !st) {
    const char *k = p->tok[p->pos++];
    if (strcmp(k, "material") == 0) {
      st = word(p, k, &n);
      if (st)
        return st;
      in.material = find_material(s, n);
      if (in.material < 0)
        return fail(p, "instance: no material named '%s' defined before", n, NULL);
    } else if (strcmp(k, "translate") == 0) {
      st = vec3d(p, k, -1e30, 1e30, in.translate);
    } else if (strcmp(k, "rotate") == 0) {
      double axis[3], deg;
      st = vec3d(p, k, -1e30, 1e30, axis);
      if (!st)
        st = number(p, k, -1e6, 1e6, &deg);
      if (!st && !(dot3(axis, axis) > 0))
        return fail(p, "rotate: the axis must not be zero", NULL, NULL);
      if (!st)
        scene_instance_rotate(&in, axis, deg);
    } else if (strcmp(k, "scale") == 0) {
      st = number(p, k, 1e-12, 1e12, &in.scale);
    } else {
      return fail(p, "instance: unknown clause '%s' (material, translate, rotate, scale)", k, NULL);
    }
  }
  if (st)
    return st;
  if (in.material < 0) {
    /* The default material: plain grey diffuse, added once on demand. */
    int d = find_material(s, "default");
    if (d < 0) {
      if (s->material_count == SCENE_MAX_MATERIALS)
        return fail(p, "more than 32 materials", NULL, NULL);
      scene_material *m = &s->materials[d = s->material_count++];
      material_defaults(m);
      strcpy(m->name, "default");
    }
    in.material = d;
  }
  s->instances[s->instance_count++] = in;
  return GF_OK;
}

static gf_status parse_light(parser *p, scene *s) {
  if (s->light_count == SCENE_MAX_LIGHTS)
    return fail(p, "more than 8 lights", NULL, NULL);
  scene_light l;
  memset(&l, 0, sizeof l);
  l.color[0] = l.color[1] = l.color[2] = 1;
  int have_pos = 0;
  gf_status st = GF_OK;
  while (more(p) && !st) {
    const char *k = p->tok[p->pos++];
    if (strcmp(k, "direction") == 0 || strcmp(k, "point") == 0) {
      if (have_pos)
        return fail(p, "light: give one of 'direction' or 'point'", NULL, NULL);
      l.point = k[0] == 'p';
      st = vec3f(p, k, -1e30, 1e30, l.pos);
      have_pos = 1;
      if (!st && !l.point && !(l.pos[0] * l.pos[0] + l.pos[1] * l.pos[1] + l.pos[2] * l.pos[2] > 0))
        return fail(p, "light: the direction must not be zero", NULL, NULL);
    } else if (strcmp(k, "color") == 0) {
      st = vec3f(p, k, 0, 1e6, l.color);
    } else if (strcmp(k, "shadow") == 0) {
      l.shadow = 1;
    } else {
      return fail(p, "light: unknown clause '%s' (direction, point, color, shadow)", k, NULL);
    }
  }
  if (st)
    return st;
  if (!have_pos)
    return fail(p, "light needs 'direction X Y Z' or 'point X Y Z'", NULL, NULL);
  if (!l.point) {
    float len = sqrtf(l.pos[0] * l.pos[0] + l.pos[1] * l.pos[1] + l.pos[2] * l.pos[2]);
    for (int i = 0; i < 3; i++)
      l.pos[i] /= len;
  }
  s->lights[s->light_count++] = l;
  return GF_OK;
}

static gf_status parse_environment(parser *p, scene *s) {
  scene_env *e = &s->env;
  const char *kind;
  gf_status st = word(p, "environment", &kind);
  if (st)
    return st;
  if (strcmp(kind, "sky") == 0) {
    e->kind = SCENE_ENV_SKY;
    while (more(p) && !st) {
      const char *k = p->tok[p->pos++];
      if (strcmp(k, "zenith") == 0)
        st = vec3f(p, k, 0, 1e6, e->zenith);
      else if (strcmp(k, "horizon") == 0)
        st = vec3f(p, k, 0, 1e6, e->horizon);
      else if (strcmp(k, "ground") == 0)
        st = vec3f(p, k, 0, 1e6, e->ground);
      else
        return fail(p, "environment sky: unknown clause '%s' (zenith, horizon, ground)", k, NULL);
    }
    return st;
  }
  if (strcmp(kind, "map") == 0) {
    const char *path;
    e->kind = SCENE_ENV_MAP;
    st = word(p, "environment map", &path);
    if (!st)
      st = image_ref(p, s, path, &e->image);
    while (more(p) && !st) {
      const char *k = p->tok[p->pos++];
      double v;
      if (strcmp(k, "intensity") == 0) {
        st = number(p, k, 0, 1e6, &v);
        e->intensity = (float)v;
      } else if (strcmp(k, "rotate") == 0) {
        st = number(p, k, -360, 360, &v);
        e->rotate = (float)v;
      } else {
        return fail(p, "environment map: unknown clause '%s' (intensity, rotate)", k, NULL);
      }
    }
    return st;
  }
  return fail(p, "environment: '%s' is not sky or map", kind, NULL);
}

static gf_status statement(parser *p, scene *s, int *have_camera, int *have_env) {
  const char *k = p->tok[p->pos++];
  double v, w;
  gf_status st;
  if (strcmp(k, "camera") == 0) {
    if (*have_camera)
      return fail(p, "a second camera statement", NULL, NULL);
    return parse_camera(p, s, have_camera);
  }
  if (strcmp(k, "material") == 0)
    return parse_material(p, s);
  if (strcmp(k, "object") == 0)
    return parse_object(p, s);
  if (strcmp(k, "instance") == 0)
    return parse_instance(p, s);
  if (strcmp(k, "light") == 0)
    return parse_light(p, s);
  if (strcmp(k, "environment") == 0 || strcmp(k, "background") == 0) {
    if (*have_env)
      return fail(p, "a second background or environment statement", NULL, NULL);
    *have_env = 1;
  }
  if (strcmp(k, "environment") == 0)
    return parse_environment(p, s);
  if (strcmp(k, "size") == 0) {
    st = number(p, k, 1, SCENE_MAX_SIZE, &v);
    if (!st)
      st = number(p, k, 1, SCENE_MAX_SIZE, &w);
    if (!st && (v != floor(v) || w != floor(w)))
      return fail(p, "size: whole numbers, please", NULL, NULL);
    s->width = (int)v, s->height = (int)w;
  } else if (strcmp(k, "depth") == 0) {
    st = number(p, k, 0, SCENE_MAX_DEPTH, &v);
    if (!st && v != floor(v))
      return fail(p, "depth: a whole number, please", NULL, NULL);
    s->depth = (int)v;
  } else if (strcmp(k, "lookup") == 0) {
    const char *m;
    st = word(p, k, &m);
    if (!st && scene_lookup_parse(m, &s->lookup))
      return fail(p, "lookup: '%s' is not nearest, linear, refine or bvh", m, NULL);
  } else if (strcmp(k, "background") == 0) {
    st = vec3f(p, k, 0, 1e6, s->background);
    s->env.kind = SCENE_ENV_COLOR;
  } else if (strcmp(k, "samples") == 0) {
    st = number(p, k, 1, SCENE_MAX_SAMPLES, &v);
    int q = (int)floor(sqrt(v) + 0.5);
    if (!st && (v != floor(v) || q * q != (int)v))
      return fail(p, "samples: a square number (1, 4, 9, 16, 25, 36, 49 or 64), please", NULL,
                  NULL);
    s->samples = (int)v;
  } else if (strcmp(k, "ambient") == 0) {
    st = vec3f(p, k, 0, 1e6, s->ambient);
  } else if (strcmp(k, "assets") == 0) {
    const char *d;
    st = word(p, k, &d);
    if (!st && s->assets)
      return fail(p, "a second assets statement", NULL, NULL);
    if (!st && !*d)
      return fail(p, "assets: empty path", NULL, NULL);
    if (!st && !(s->assets = resolve(p, d)))
      return gf_error_set(p->err, GF_ERR_NOMEM, "%s: out of memory", p->path);
  } else if (strcmp(k, "epsilon") == 0) {
    st = number(p, k, 1e-30, 1e30, &s->epsilon);
  } else {
    return fail(p, "unknown statement '%s'", k, NULL);
  }
  if (!st && more(p))
    return fail(p, "%s: unexpected '%s'", k, p->tok[p->pos]);
  return st;
}

gf_status scene_parse(const char *text, size_t size, const char *path, scene **out, gf_error *err) {
  *out = NULL;
  if (size > SCENE_MAX_BYTES)
    return gf_error_set(err, GF_ERR_LIMIT, "%s: larger than the %u bytes a scene may have", path,
                        SCENE_MAX_BYTES);
  scene *s = calloc(1, sizeof *s);
  char *buf = malloc(SCENE_MAX_LINE + 1);
  parser p = {path, 0, err, {0}, 0, 0, NULL};
  const char *slash = strrchr(path, '/');
  size_t nd = slash ? (size_t)(slash - path) + 1 : 0;
  p.base_dir = malloc(nd + 1);
  s->path = malloc(strlen(path) + 1);
  if (!s || !buf || !p.base_dir || !s->path) {
    free(buf);
    free(p.base_dir);
    scene_free(s);
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", path);
  }
  strcpy(s->path, path);
  memcpy(p.base_dir, path, nd);
  p.base_dir[nd] = '\0';
  s->camera.up[1] = 1;
  s->camera.fov = 45;
  s->depth = 2;
  s->lookup = SCENE_LOOKUP_REFINE;
  for (int i = 0; i < 3; i++)
    s->ambient[i] = 0.1f;
  /* No background or environment statement: the default sky. */
  static const float zenith[3] = {0.18f, 0.32f, 0.62f}, horizon[3] = {0.78f, 0.82f, 0.88f},
                     ground[3] = {0.24f, 0.22f, 0.2f};
  s->env.kind = SCENE_ENV_SKY;
  memcpy(s->env.zenith, zenith, sizeof zenith);
  memcpy(s->env.horizon, horizon, sizeof horizon);
  memcpy(s->env.ground, ground, sizeof ground);
  s->env.image = -1;
  s->env.intensity = 1;
  s->samples = 1;
  gf_status st = GF_OK;
  int have_header = 0, have_camera = 0, have_env = 0;
  size_t at = 0;
  while (at < size && !st) {
    p.line++;
    size_t end = at;
    while (end < size && text[end] != '\n')
      end++;
    if (end - at > SCENE_MAX_LINE) {
      st = fail(&p, "line longer than 4096 bytes", NULL, NULL);
      break;
    }
    if (memchr(text + at, '\0', end - at)) {
      st = fail(&p, "NUL byte in the text (is this a scene file?)", NULL, NULL);
      break;
    }
    memcpy(buf, text + at, end - at);
    buf[end - at] = '\0';
    at = end + 1;
    st = tokenize(&p, buf);
    if (st || p.ntok == 0)
      continue;
    if (!have_header) {
      if (strcmp(p.tok[0], "gf-scene") != 0 || p.ntok != 2) {
        st = fail(&p, "not a gf scene: the first statement must be 'gf-scene 1'", NULL, NULL);
      } else {
        char *e;
        long major = strtol(p.tok[1], &e, 10);
        if (e == p.tok[1] || (*e != '\0' && *e != '.'))
          st = fail(&p, "bad version '%s'", p.tok[1], NULL);
        else if (major != 1)
          st = gf_error_set(err, GF_ERR_UNSUPPORTED,
                            "%s:%d: scene version %s is not supported (1.x is)", path, p.line,
                            p.tok[1]);
      }
      have_header = 1;
      continue;
    }
    st = statement(&p, s, &have_camera, &have_env);
  }
  if (!st && !have_header)
    st = gf_error_set(err, GF_ERR_FORMAT, "%s: empty scene (no 'gf-scene 1' line)", path);
  if (!st && !have_camera)
    st = gf_error_set(err, GF_ERR_FORMAT, "%s: no camera statement", path);
  if (!st && s->instance_count == 0)
    st = gf_error_set(err, GF_ERR_FORMAT, "%s: no instance", path);
  free(buf);
  free(p.base_dir);
  if (!st)
    st = scene_set_assets(s, NULL, err);
  if (st) {
    scene_free(s);
    return st;
  }
  *out = s;
  return GF_OK;
}

gf_status scene_set_assets(scene *s, const char *dir, gf_error *err) {
  char *base = NULL;
  if (dir) {
    base = malloc(strlen(dir) + 2);
    if (base)
      sprintf(base, "%s/", dir);
  } else if (s->assets) {
    base = malloc(strlen(s->assets) + 2);
    if (base)
      sprintf(base, "%s/", s->assets);
  } else {
    const char *slash = strrchr(s->path, '/');
    size_t nd = slash ? (size_t)(slash - s->path) + 1 : 0;
    base = malloc(nd + 1);
    if (base)
      memcpy(base, s->path, nd), base[nd] = '\0';
  }
  if (!base)
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", s->path);
  for (int i = 0; i < s->object_count; i++) {
    const char *g = s->objects[i].gfp_given;
    size_t nb = g[0] == '/' ? 0 : strlen(base);
    char *r = malloc(nb + strlen(g) + 1);
    if (!r) {
      free(base);
      return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", s->path);
    }
    memcpy(r, base, nb);
    strcpy(r + nb, g);
    free(s->objects[i].gfp);
    s->objects[i].gfp = r;
  }
  free(base);
  return GF_OK;
}

gf_status scene_read(const char *path, scene **out, gf_error *err) {
  void *data = NULL;
  size_t size = 0;
  *out = NULL;
  gf_status st = gf_read_file(path, SCENE_MAX_BYTES, &data, &size, err);
  if (st)
    return st;
  st = scene_parse(data, size, path, out, err);
  gf_free(data);
  return st;
}

void scene_free(scene *s) {
  if (!s)
    return;
  for (int i = 0; i < s->object_count; i++) {
    free(s->objects[i].gfp_given);
    free(s->objects[i].gfp);
    free(s->objects[i].mesh);
  }
  for (int i = 0; i < s->image_count; i++) {
    free(s->images[i].path);
    free(s->images[i].rgb);
  }
  free(s->assets);
  free(s->path);
  free(s);
}
