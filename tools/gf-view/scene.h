/* tools/gf-view/scene.h - the gf-view scene: objects (a .gfp each, and the
 * original mesh the reference renderer traces), instances with transforms,
 * materials, lights, camera and bounce depth. The text format is specified in
 * formats/scene.md; this parser follows it exactly. Safe on untrusted input:
 * every count has a limit below, every number must be finite, and a bad line
 * is reported as "FILE:LINE: what is wrong". */
#ifndef GF_VIEW_SCENE_H
#define GF_VIEW_SCENE_H

#include <stddef.h>

#include "gf/status.h"

#define SCENE_MAX_OBJECTS 16
#define SCENE_MAX_INSTANCES 32
#define SCENE_MAX_MATERIALS 32
#define SCENE_MAX_LIGHTS 8
#define SCENE_MAX_DEPTH 8
#define SCENE_MAX_NAME 63
#define SCENE_MAX_LINE 4096
#define SCENE_MAX_BYTES (1u << 20)
#define SCENE_MAX_SIZE 8192 /* image width and height */
#define SCENE_MAX_IMAGES 8     /* image files: the environment map and textures */
#define SCENE_MAX_SAMPLES 64   /* samples per pixel (a square: 1, 4, 9, ... 64) */

typedef enum scene_lookup {
  SCENE_LOOKUP_NEAREST = 0,
  SCENE_LOOKUP_LINEAR = 1,
  SCENE_LOOKUP_REFINE = 2,
  SCENE_LOOKUP_BVH = 3 /* no field: exact BVH traversal of the meshes (render_bvh.h) */
} scene_lookup;

/* "nearest", "linear", "refine", "bvh". */
const char *scene_lookup_name(scene_lookup mode);
/* Returns 0 and sets *mode for a known name, -1 otherwise. */
int scene_lookup_parse(const char *name, scene_lookup *mode);

typedef struct scene_material {
  char name[SCENE_MAX_NAME + 1];
  float diffuse[3]; /* linear RGB albedo */
  int colormap;     /* 1: albedo from the object's color map where it has one */
  float mirror;     /* reflectivity in [0,1] */
  float ior;        /* > 0: glass with this index of refraction (mirror is then ignored) */
  float tint[3];    /* glass: transmitted color, default 1 1 1 */
  int self;         /* 1: reflection/refraction rays may hit the instance itself */
  float metal[3];   /* the reflection's colour at normal incidence (Schlick's F0); 1 1 1:
                       an untinted mirror */
  float specular;   /* Blinn-Phong highlight strength, 0: none */
  float shininess;  /* Blinn-Phong exponent */
  int texture;      /* SCENE_TEXTURE_* */
  float checker[3]; /* the checker's second colour (the first is diffuse) */
  float tex_scale;  /* object units per checker square or per image repeat */
  int image;        /* SCENE_TEXTURE_IMAGE: index into scene.images */
} scene_material;

enum { SCENE_TEXTURE_NONE = 0, SCENE_TEXTURE_CHECKER = 1, SCENE_TEXTURE_IMAGE = 2 };
enum { SCENE_ENV_COLOR = 0, SCENE_ENV_SKY = 1, SCENE_ENV_MAP = 2 };

/* An image file a scene names (environment map or texture): linear RGB,
 * row 0 at the top, loaded by scene_load_images (image.c). */
typedef struct scene_image {
  char *path; /* resolved against the scene's folder */
  int line;   /* the scene line that names it, for messages */
  int width, height;
  float *rgb; /* 3 per pixel, or NULL before loading */
} scene_image;

/* The light of rays that hit nothing: formats/scene.md, "Environment". */
typedef struct scene_env {
  int kind;          /* SCENE_ENV_*: background colour, procedural sky, lat-long map */
  float zenith[3], horizon[3], ground[3]; /* the sky's colours */
  int image;         /* SCENE_ENV_MAP: index into scene.images */
  float intensity;   /* the map's scale factor */
  float rotate;      /* the map's turn about +y, degrees */
} scene_env;

typedef struct scene_light {
  int point; /* 0: directional (pos is the direction towards the light), 1: point */
  float pos[3];
  float color[3];
  int shadow; /* 1: shadow rays test whether the light is blocked */
} scene_light;

typedef struct scene_object {
  char name[SCENE_MAX_NAME + 1];
  char *gfp_given; /* the gfp clause as written */
  char *gfp;       /* resolved: against the assets folder (scene_set_assets), else the scene's */
  char *mesh;      /* original mesh for the reference renderer, resolved against the
                      scene's folder, or NULL */
  int line;        /* the scene line that defines it, for messages */
} scene_object;

typedef struct scene_instance {
  int object;
  int material;
  double translate[3];
  double rotate[9]; /* row-major rotation, accumulated from the rotate clauses */
  double scale;     /* uniform, > 0 */
  int line;         /* the scene line that places it, for messages */
} scene_instance;

typedef struct scene_camera {
  double eye[3], target[3], up[3];
  double fov;       /* vertical, degrees, in (0, 180) */
  double near, far; /* 0: chosen from the scene's bounds */
} scene_camera;

typedef struct scene {
  char *path;        /* as given */
  char *assets;      /* the assets statement resolved against the scene's folder, or NULL */
  int width, height; /* 0: not given */
  scene_camera camera;
  int depth;
  scene_lookup lookup;
  float background[3];
  float ambient[3];
  scene_env env;  /* kind SCENE_ENV_COLOR: background[] */
  int samples;    /* per pixel, a square; 1 unless given */
  int image_count;
  scene_image images[SCENE_MAX_IMAGES];
  double epsilon; /* 0: 1e-4 |eye - target| */
  int light_count, material_count, object_count, instance_count;
  scene_light lights[SCENE_MAX_LIGHTS];
  scene_material materials[SCENE_MAX_MATERIALS];
  scene_object objects[SCENE_MAX_OBJECTS];
  scene_instance instances[SCENE_MAX_INSTANCES];
} scene;

/* Parses scene text (size bytes; need not be NUL-terminated). `path` names the
 * file in messages and is the base that relative paths in the scene are
 * resolved against. Free with scene_free(). */
gf_status scene_parse(const char *text, size_t size, const char *path, scene **out, gf_error *err);

/* Reads and parses a scene file (at most SCENE_MAX_BYTES). */
gf_status scene_read(const char *path, scene **out, gf_error *err);

void scene_free(scene *s);

/* Reads every image the scene names (image.c): OpenEXR, channels R G B (HALF
 * or FLOAT, A ignored), at most SCENE_MAX_IMAGE_SIDE pixels a side. A bad
 * file fails with one line "SCENE:LINE: FILE: what is wrong". */
#define SCENE_MAX_IMAGE_SIDE 8192
gf_status scene_load_images(scene *s, gf_error *err);

/* The environment's light in unit direction d (linear RGB, not clamped):
 * formats/scene.md, "Environment". Both renderers compute exactly this. */
void scene_env_color(const scene *s, const double d[3], double out[3]);

/* Bilinear lookup of image k at continuous texel coordinates (x, y) (texel
 * centres at whole numbers + 0.5), x repeating, y repeating (wrap_y 1) or
 * clamped to the edge rows (wrap_y 0). */
void scene_image_bilinear(const scene *s, int k, double x, double y, int wrap_y, double out[3]);

/* The diffuse albedo of material m at object-space point p (textures). */
void scene_material_albedo(const scene *s, const scene_material *m, const double p[3],
                           double out[3]);

/* Resolves every object's relative gfp path against `dir` (relative to the
 * working directory), or, for dir NULL, against the scene's assets folder
 * or else the scene's own folder. Absolute paths stay as written. */
gf_status scene_set_assets(scene *s, const char *dir, gf_error *err);

/* ---- Conventions both renderers share (formats/scene.md, "Rendering") ---- */

/* The distance secondary rays start off their surface, and below which a hit
 * counts as the origin itself: s->epsilon, or 1e-4 |eye - target|. */
double scene_epsilon(const scene *s);

/* Near and far planes: the camera's, or 0.01 and 100 times |eye - target|. */
void scene_camera_planes(const scene *s, double *near_plane, double *far_plane);

/* The camera's orthonormal frame: right, up, and forward (toward the target). */
void scene_camera_frame(const scene *s, double right[3], double up[3], double forward[3]);

/* The primary ray through pixel centre (px + 0.5, py + 0.5) of a width x height
 * image, row 0 at the top: origin the eye, direction unit length. */
void scene_camera_ray(const scene *s, int width, int height, int px, int py, double dir[3]);

/* Column-major view and projection matrices (OpenGL's convention) for the
 * camera at aspect ratio width / height. */
void scene_camera_matrices(const scene *s, double aspect, float view[16], float proj[16]);

/* Linear RGB in [0,1] (clamped) to an 8-bit sRGB value, rounded to nearest. */
unsigned char scene_srgb8(double linear);

/* The 3x4 row-major object-to-world matrix of an instance: T * R * S. */
void scene_instance_matrix(const scene_instance *inst, double m[12]);

/* Its inverse (world-to-object), also 3x4 row-major. */
void scene_instance_inverse(const scene_instance *inst, double m[12]);

/* Left-multiplies the instance's rotation by a rotation of `degrees` about
 * `axis` (need not be unit; zero axis: no change). */
void scene_instance_rotate(scene_instance *inst, const double axis[3], double degrees);

#endif
