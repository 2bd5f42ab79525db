/* The gf-view scene format (formats/scene.md): parsing, defaults, paths,
 * instance transforms, the camera conventions both renderers share, and
 * malformed input (every prefix and byte flips of a valid scene). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"
#include "test_support.h"

static const char *valid = "gf-scene 1.3   # a later minor version is accepted\n"
                           "\n"
                           "camera eye 0 1 5 target 0 0 0 fov 40\n"
                           "size 320 200\n"
                           "depth 3\n"
                           "lookup linear\n"
                           "background 0.1 0.2 0.3\n"
                           "light direction 0 2 0 color 0.5 0.5 0.5\n"
                           "light point 1 2 3\n"
                           "material chrome diffuse 0.9 0.9 0.9 mirror 0.8 self\n"
                           "material glass glass 1.5 tint 0.9 1 1\n"
                           "object ball gfp ball.gfp mesh ../meshes/ball.obj\n"
                           "object \"my cow\" gfp \"/abs/cow file.gfp\"\n"
                           "instance ball material chrome translate 1 2 3 rotate 0 0 1 90 scale 2\n"
                           "instance my-cow\n"
                           "instance ball material glass rotate 1 0 0 90 rotate 0 1 0 90\n";

static scene *parse(const char *text, gf_error *err) {
  scene *s = NULL;
  scene_parse(text, strlen(text), "dir/sub/test.scene", &s, err);
  return s;
}

static void apply(const double m[12], const double p[3], double out[3]) {
  for (int i = 0; i < 3; i++)
    out[i] = m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3];
}

static void test_valid(void) {
  gf_error err = {0};
  /* The quoted object name holds a space, which names do not allow. */
  scene *bad = parse(valid, &err);
  CHECK(bad == NULL);
  CHECK(strstr(err.message, "dir/sub/test.scene:13: object name 'my cow'") != NULL);
  char *text = malloc(strlen(valid) + 1);
  strcpy(text, valid);
  char *q = strstr(text, "\"my cow\"");
  memcpy(q, "my-cow  ", 8);
  scene *s = parse(text, &err);
  CHECK(s != NULL);
  if (!s) {
    printf("%s\n", err.message);
    free(text);
    return;
  }
  CHECK_INT(s->width, 320);
  CHECK_INT(s->height, 200);
  CHECK_INT(s->depth, 3);
  CHECK_INT(s->lookup, SCENE_LOOKUP_LINEAR);
  CHECK_NEAR(s->camera.fov, 40, 0);
  CHECK_NEAR(s->camera.up[1], 1, 0);    /* default up */
  CHECK_NEAR(s->ambient[0], 0.1, 1e-7); /* default ambient */
  CHECK_INT(s->light_count, 2);
  CHECK_NEAR(s->lights[0].pos[1], 1, 1e-7); /* directions are normalized */
  CHECK_INT(s->lights[1].point, 1);
  CHECK_NEAR(s->lights[1].color[2], 1, 0);
  CHECK_INT(s->material_count, 3); /* chrome, glass, and "default" for the cow */
  CHECK_NEAR(s->materials[0].mirror, 0.8, 1e-7);
  CHECK_INT(s->materials[0].self, 1);
  CHECK_NEAR(s->materials[1].ior, 1.5, 1e-7);
  CHECK(strcmp(s->materials[2].name, "default") == 0);
  CHECK_INT(s->instances[1].material, 2);
  CHECK_INT(s->object_count, 2);
  CHECK(strcmp(s->objects[0].gfp, "dir/sub/ball.gfp") == 0);
  CHECK(strcmp(s->objects[0].mesh, "dir/sub/../meshes/ball.obj") == 0);
  CHECK(strcmp(s->objects[1].gfp, "/abs/cow file.gfp") == 0);
  CHECK(s->objects[1].mesh == NULL);
  CHECK_OK(scene_set_assets(s, "elsewhere", &err), &err);
  CHECK(strcmp(s->objects[0].gfp, "elsewhere/ball.gfp") == 0);
  CHECK(strcmp(s->objects[1].gfp, "/abs/cow file.gfp") == 0);

  /* T R S: (1, 0, 0) scaled by 2, turned 90 degrees about z, moved by (1, 2, 3). */
  double m[12], inv[12], p[3] = {1, 0, 0}, w[3], back[3];
  scene_instance_matrix(&s->instances[0], m);
  scene_instance_inverse(&s->instances[0], inv);
  apply(m, p, w);
  CHECK_NEAR(w[0], 1, 1e-12);
  CHECK_NEAR(w[1], 4, 1e-12);
  CHECK_NEAR(w[2], 3, 1e-12);
  apply(inv, w, back);
  for (int i = 0; i < 3; i++)
    CHECK_NEAR(back[i], p[i], 1e-12);
  /* Rotations compose in the order written: x by 90 first, then y by 90:
   * (0, 1, 0) -> (0, 0, 1) -> (1, 0, 0). */
  double y[3] = {0, 1, 0};
  scene_instance_matrix(&s->instances[2], m);
  apply(m, y, w);
  CHECK_NEAR(w[0], 1, 1e-12);
  CHECK_NEAR(w[1], 0, 1e-12);
  CHECK_NEAR(w[2], 0, 1e-12);
  scene_free(s);
  free(text);
}

/* The GL projection puts the point seen through pixel (x, y) at that pixel's
 * centre: the rasterizer and the reference's camera rays agree. */
static void test_camera(void) {
  gf_error err = {0};
  scene *s = parse("gf-scene 1\ncamera eye 1 2 6 target -0.5 0.3 0 up 0 1 0.2 fov 50\n"
                   "object a gfp a.gfp\ninstance a\n",
                   &err);
  CHECK(s != NULL);
  if (!s)
    return;
  int W = 64, H = 40;
  float view[16], proj[16];
  scene_camera_matrices(s, (double)W / H, view, proj);
  int pix[4][2] = {{0, 0}, {63, 39}, {31, 20}, {10, 33}};
  for (int k = 0; k < 4; k++) {
    double d[3];
    scene_camera_ray(s, W, H, pix[k][0], pix[k][1], d);
    CHECK_NEAR(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1, 1e-12);
    double p[4] = {s->camera.eye[0] + 3 * d[0], s->camera.eye[1] + 3 * d[1],
                   s->camera.eye[2] + 3 * d[2], 1};
    double e[4] = {0}, c[4] = {0};
    for (int r = 0; r < 4; r++)
      for (int j = 0; j < 4; j++)
        e[r] += view[j * 4 + r] * p[j];
    for (int r = 0; r < 4; r++)
      for (int j = 0; j < 4; j++)
        c[r] += proj[j * 4 + r] * e[j];
    double nx = c[0] / c[3], ny = c[1] / c[3];
    CHECK_NEAR((nx + 1) / 2 * W, pix[k][0] + 0.5, 1e-4);
    CHECK_NEAR((1 - ny) / 2 * H, pix[k][1] + 0.5, 1e-4);
    CHECK(c[2] / c[3] > -1 && c[2] / c[3] < 1); /* between near and far */
  }
  double n, f;
  scene_camera_planes(s, &n, &f);
  double dist = sqrt(1.5 * 1.5 + 1.7 * 1.7 + 36);
  CHECK_NEAR(n, 0.01 * dist, 1e-12);
  CHECK_NEAR(f, 100 * dist, 1e-9);
  CHECK_NEAR(scene_epsilon(s), 1e-4 * dist, 1e-15);
  CHECK_INT(scene_srgb8(0), 0);
  CHECK_INT(scene_srgb8(1), 255);
  CHECK_INT(scene_srgb8(2), 255);
  CHECK_INT(scene_srgb8(-1), 0);
  CHECK_INT(scene_srgb8(0.5), 188); /* 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354 */
  CHECK_INT(scene_srgb8(0.001), 3); /* the linear toe: 12.92 * 0.001 * 255 = 3.3 */
  scene_free(s);
}

static void expect_error(const char *text, const char *message) {
  gf_error err = {0};
  scene *s = parse(text, &err);
  CHECK(s == NULL);
  if (!strstr(err.message, message)) {
    gf_test_fail(__FILE__, __LINE__, "error '%s' does not contain '%s'", err.message, message);
  }
  scene_free(s);
}

static void test_errors(void) {
  const char *cam = "gf-scene 1\ncamera eye 0 0 4 target 0 0 0\n";
  char buf[8192];
#define WITH(x) (snprintf(buf, sizeof buf, "%s%s", cam, x), buf)
  expect_error("", "empty scene");
  expect_error("camera eye 0 0 1 target 0 0 0\n", ":1: not a gf scene");
  expect_error("gf-scene 2\n", ":1: scene version 2 is not supported");
  expect_error("gf-scene x\n", ":1: bad version 'x'");
  expect_error(WITH("object a gfp a.gfp\n"), "no instance");
  expect_error("gf-scene 1\nobject a gfp a.gfp\ninstance a\n", "no camera statement");
  expect_error(WITH("camera eye 0 0 4 target 0 0 1\n"), ":3: a second camera statement");
  expect_error(WITH("depth 1.5\n"), ":3: depth: a whole number");
  expect_error(WITH("depth 9\n"), ":3: 'depth' must be in [0, 8]");
  expect_error(WITH("depth inf\n"), "is not a finite number");
  expect_error(WITH("depth 1e999\n"), "is not a finite number");
  expect_error(WITH("depth 2 3\n"), ":3: depth: unexpected '3'");
  expect_error(WITH("background 1 1\n"), ":3: 'background' needs more numbers");
  expect_error(WITH("lookup bilinear\n"), "is not nearest, linear, refine or bvh");
  expect_error(WITH("light color 1 1 1\n"), "light needs 'direction X Y Z' or 'point X Y Z'");
  expect_error(WITH("light direction 0 0 0\n"), "the direction must not be zero");
  expect_error(WITH("material m shiny\n"), "unknown clause 'shiny'");
  expect_error(WITH("material m glass 0.5\n"), "'glass' must be in [1, 4]");
  expect_error(WITH("material bad/name\n"), "may hold only letters");
  expect_error(WITH("object a\ninstance a\n"), ":3: object 'a' needs 'gfp PATH'");
  expect_error(WITH("object a gfp a.gfp gfp b.gfp\n"), "'gfp' given twice");
  expect_error(WITH("object a gfp \"\"\n"), "empty path");
  expect_error(WITH("object a gfp a.gfp\ninstance a scale 0\n"), "'scale' must be in");
  expect_error(WITH("object a gfp a.gfp\ninstance a rotate 0 0 0 10\n"),
               "the axis must not be zero");
  expect_error(WITH("object a gfp a.gfp\ninstance a material none\n"), "no material named 'none'");
  expect_error(WITH("instance a\n"), "no object named 'a' defined before");
  expect_error(WITH("size 0 10\n"), "'size' must be in [1, 8192]");
  expect_error(WITH("assets a\nassets b\n"), "a second assets statement");
  expect_error("gf-scene 1\ncamera eye 0 0 4 target 0 0 4\n", "eye and target are the same point");
  expect_error("gf-scene 1\ncamera eye 0 0 4\n", "camera needs 'eye X Y Z' and 'target X Y Z'");
  expect_error("gf-scene 1\ncamera eye 0 0 4 target 0 0 0 near 2 far 1\n", "'far' must be greater");
  /* Limits. */
  size_t at = (size_t)snprintf(buf, sizeof buf, "%sobject a gfp a.gfp\n", cam);
  for (int i = 0; i <= SCENE_MAX_INSTANCES; i++)
    at += (size_t)snprintf(buf + at, sizeof buf - at, "instance a\n");
  expect_error(buf, "more than 32 instances");
  at = (size_t)snprintf(buf, sizeof buf, "%s", cam);
  for (int i = 0; i <= SCENE_MAX_OBJECTS; i++)
    at += (size_t)snprintf(buf + at, sizeof buf - at, "object o%d gfp a.gfp mesh m.obj\n", i);
  expect_error(buf, "more than 16 objects");
  at = (size_t)snprintf(buf, sizeof buf, "%s#", cam);
  memset(buf + at, 'x', 4200);
  buf[at + 4200] = '\0';
  expect_error(buf, ":3: line longer than 4096 bytes");
  char *words = malloc(1000);
  strcpy(words, "gf-scene 1\nambient");
  for (int i = 0; i < 70; i++)
    strcat(words, " 1");
  expect_error(words, ":2: more than 64 words");
  free(words);
  gf_error err = {0};
  scene *s = NULL;
  CHECK_STATUS(scene_parse("gf-scene 1\n", SCENE_MAX_BYTES + 1, "big.scene", &s, &err),
               GF_ERR_LIMIT);
  const char nul[] = "gf-scene 1\ncamera\0 eye";
  CHECK_STATUS(scene_parse(nul, sizeof nul - 1, "nul.scene", &s, &err), GF_ERR_FORMAT);
  CHECK(strstr(err.message, "nul.scene:2: NUL byte") != NULL);
#undef WITH
}

/* Every prefix of a valid scene, and every single-byte change to it, either
 * parses or fails with a message: never a crash or a leak (ASan builds). */
static void test_truncations_and_flips(void) {
  const char *text = "gf-scene 1\ncamera eye 0 1 5 target 0 0 0 up 0 1 0 fov 40\ndepth 2\n"
                     "material chrome mirror 0.8\nobject ball gfp ball.gfp mesh ball.obj\n"
                     "instance ball material chrome rotate 0 1 0 30 translate 1 0 0 scale 0.5\n";
  size_t n = strlen(text);
  int parsed = 0, failed = 0;
  char *buf = malloc(n + 1);
  for (size_t len = 0; len <= n; len++) {
    gf_error err = {0};
    scene *s = NULL;
    gf_status st = scene_parse(text, len, "t.scene", &s, &err);
    if (st == GF_OK) {
      parsed++;
      CHECK(s != NULL);
    } else {
      failed++;
      CHECK(s == NULL && err.message[0] != '\0');
    }
    scene_free(s);
  }
  CHECK(parsed >= 1);
  CHECK(failed >= 1);
  static const char flips[] = {'\0', ' ', '\n', '"', '#', '-', '9', 'x', '\x80'};
  for (size_t i = 0; i < n; i++)
    for (size_t f = 0; f < sizeof flips; f++) {
      memcpy(buf, text, n + 1);
      buf[i] = flips[f];
      gf_error err = {0};
      scene *s = NULL;
      gf_status st = scene_parse(buf, n, "t.scene", &s, &err);
      CHECK(st == GF_OK ? s != NULL : (s == NULL && err.message[0] != '\0'));
      scene_free(s);
    }
  free(buf);
}

int main(void) {
  test_valid();
  test_camera();
  test_errors();
  test_truncations_and_flips();
  return gf_test_finish("test_view_scene");
}
