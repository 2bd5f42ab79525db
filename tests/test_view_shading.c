/* gf-view's shading words (formats/scene.md 1.1): the new statements and
 * clauses parsed with their defaults and ranges, and what both renderers
 * compute from them (image.c): the sky, the lat-long map and the bilinear
 * lookup, the checker and image textures. No GL, no files but the test's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"
#include "test_support.h"

static scene *parse(const char *text, gf_error *err) {
  scene *s = NULL;
  scene_parse(text, strlen(text), "dir/test.scene", &s, err);
  return s;
}

#define HEAD "gf-scene 1.1\ncamera eye 0 0 4 target 0 0 0\nobject a gfp a.gfp\n"

static void test_parse(void) {
  gf_error err = {0};
  /* Defaults: the sky, one sample, untinted mirrors, no highlights. */
  scene *s = parse(HEAD "material m\ninstance a material m\nlight direction 0 1 0\n", &err);
  CHECK(s != NULL);
  if (!s)
    return;
  CHECK_INT(s->env.kind, SCENE_ENV_SKY);
  CHECK_INT(s->samples, 1);
  CHECK_NEAR(s->env.zenith[2], 0.62, 1e-7);
  CHECK_NEAR(s->materials[0].metal[1], 1, 0);
  CHECK_NEAR(s->materials[0].specular, 0, 0);
  CHECK_NEAR(s->materials[0].shininess, 64, 0);
  CHECK_INT(s->materials[0].texture, SCENE_TEXTURE_NONE);
  CHECK_INT(s->lights[0].shadow, 0);
  scene_free(s);
  s = parse(HEAD "background 0.1 0.2 0.3\ninstance a\n", &err);
  CHECK(s && s->env.kind == SCENE_ENV_COLOR);
  scene_free(s);
  /* Everything given. */
  s = parse(HEAD "environment map sky.exr intensity 2 rotate 90\nsamples 16\n"
                 "light point 0 3 0 color 1 1 1 shadow\n"
                 "material gold mirror 0.9 metal 1 0.7 0.3 specular 2 shininess 500\n"
                 "material floor checker 0.1 0.2 0.3 tile 0.25\n"
                 "material tiles image ../tex/t.exr tile 2\n"
                 "material again image sky.exr\n"
                 "instance a material gold\n",
            &err);
  CHECK(s != NULL);
  if (!s) {
    printf("%s\n", err.message);
    return;
  }
  CHECK_INT(s->env.kind, SCENE_ENV_MAP);
  CHECK_NEAR(s->env.intensity, 2, 0);
  CHECK_NEAR(s->env.rotate, 90, 0);
  CHECK_INT(s->samples, 16);
  CHECK_INT(s->lights[0].shadow, 1);
  CHECK_NEAR(s->materials[0].metal[2], 0.3, 1e-7);
  CHECK_NEAR(s->materials[0].specular, 2, 0);
  CHECK_NEAR(s->materials[0].shininess, 500, 0);
  CHECK_INT(s->materials[1].texture, SCENE_TEXTURE_CHECKER);
  CHECK_NEAR(s->materials[1].checker[1], 0.2, 1e-7);
  CHECK_NEAR(s->materials[1].tex_scale, 0.25, 0);
  CHECK_INT(s->materials[2].texture, SCENE_TEXTURE_IMAGE);
  /* Images are found from the scene's folder, each file once, with the line
   * that named it first. */
  CHECK_INT(s->image_count, 2);
  CHECK(strcmp(s->images[0].path, "dir/sky.exr") == 0);
  CHECK_INT(s->images[0].line, 4);
  CHECK(strcmp(s->images[1].path, "dir/../tex/t.exr") == 0);
  CHECK_INT(s->materials[2].image, 1);
  CHECK_INT(s->materials[3].image, 0);
  scene_free(s);
  /* Errors name the line. */
  static const struct {
    const char *line, *message;
  } bad[] = {
      {"samples 2\n", ":4: samples: a square number"},
      {"samples 81\n", ":4: 'samples' must be in [1, 64]"},
      {"environment cube x\n", ":4: environment: 'cube' is not sky or map"},
      {"environment sky sun 1 1 1\n", "unknown clause 'sun'"},
      {"environment map\n", "'environment map' needs a value"},
      {"background 0 0 0\nenvironment sky\n", ":5: a second background or environment"},
      {"material m checker 1 1 1 image a.exr\n", "give one of 'checker' and 'image'"},
      {"material m metal 2 0 0\n", "'metal' must be in [0, 1]"},
      {"material m shininess 0\n", "'shininess' must be in [1, 10000]"},
      {"material m tile 0\n", "'tile' must be in"},
      {"light direction 0 1 0 shadows\n", "unknown clause 'shadows'"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
    char text[512];
    snprintf(text, sizeof text, HEAD "%sinstance a\n", bad[i].line);
    s = parse(text, &err);
    CHECK(s == NULL);
    if (!strstr(err.message, bad[i].message)) {
      printf("'%s': '%s' does not contain '%s'\n", bad[i].line, err.message, bad[i].message);
      CHECK(0);
    }
    scene_free(s);
  }
}

static void test_shading(void) {
  gf_error err = {0};
  scene *s = parse(HEAD "environment sky zenith 0 0 1 horizon 1 1 1 ground 0 1 0\n"
                        "material c diffuse 1 0 0 checker 0 0 1 tile 0.5\n"
                        "material t image t.exr tile 2\ninstance a\n",
                   &err);
  CHECK(s != NULL);
  if (!s)
    return;
  double c[3];
  /* The sky: the zenith straight up, the horizon at the horizon, the ground
   * from 15 degrees down (g = 1), a quarter of the way below the horizon at
   * y = -1/16 (g = 1/4: g (2 - g) = 7/16). */
  scene_env_color(s, (double[3]){0, 2, 0}, c);
  CHECK_NEAR(c[2], 1, 1e-12);
  CHECK_NEAR(c[0], 0, 1e-12);
  scene_env_color(s, (double[3]){1, 0, 0}, c);
  CHECK_NEAR(c[0], 1, 1e-12);
  scene_env_color(s, (double[3]){0, -1, 0}, c);
  CHECK_NEAR(c[0], 0, 1e-12);
  CHECK_NEAR(c[1], 1, 1e-12);
  double y = -1.0 / 16, d[3] = {sqrt(1 - y * y), y, 0};
  scene_env_color(s, d, c);
  CHECK_NEAR(c[0], 1 - 7.0 / 16, 1e-12);
  /* Above the horizon at y = 1/2: (1 - y)^4 = 1/16 of the way to the horizon. */
  d[0] = sqrt(0.75), d[1] = 0.5;
  scene_env_color(s, d, c);
  CHECK_NEAR(c[0], 1.0 / 16, 1e-12);
  CHECK_NEAR(c[2], 1, 1e-12);
  /* The checker: even squares diffuse, odd ones the second colour. */
  scene_material_albedo(s, &s->materials[0], (double[3]){0.1, 5, 0.1}, c);
  CHECK_NEAR(c[0], 1, 0);
  scene_material_albedo(s, &s->materials[0], (double[3]){0.6, 5, 0.1}, c);
  CHECK_NEAR(c[2], 1, 0);
  scene_material_albedo(s, &s->materials[0], (double[3]){-0.1, 0, 0.1}, c);
  CHECK_NEAR(c[2], 1, 0);
  scene_material_albedo(s, &s->materials[0], (double[3]){-0.1, 0, -0.1}, c);
  CHECK_NEAR(c[0], 1, 0);
  /* An image, filled in by hand: 2 x 2, texel (i, j) = (i, j, 1). */
  scene_image *im = &s->images[0];
  float px[12] = {0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
  im->width = im->height = 2;
  im->rgb = malloc(sizeof px);
  memcpy(im->rgb, px, sizeof px);
  /* At a texel centre, that texel; half way between, the mean; repeating. */
  scene_image_bilinear(s, 0, 1.5, 0.5, 1, c);
  CHECK_NEAR(c[0], 1, 1e-12);
  CHECK_NEAR(c[1], 0, 1e-12);
  scene_image_bilinear(s, 0, 1.0, 1.0, 1, c);
  CHECK_NEAR(c[0], 0.5, 1e-12);
  CHECK_NEAR(c[1], 0.5, 1e-12);
  scene_image_bilinear(s, 0, 2.0, 0.5, 1, c); /* between texel 1 and texel 0 again */
  CHECK_NEAR(c[0], 0.5, 1e-12);
  scene_image_bilinear(s, 0, 0.5 + 4, 1.5 - 6, 1, c);
  CHECK_NEAR(c[0], 0, 1e-12);
  CHECK_NEAR(c[1], 1, 1e-12);
  /* Rows clamp for maps: above row 0 stays row 0. */
  scene_image_bilinear(s, 0, 0.5, -3, 0, c);
  CHECK_NEAR(c[1], 0, 1e-12);
  /* The texture: tile 2 maps p.x = 1.5 to x = 1.5 (texel 1), p.z = 0.5 to
   * y = 0.5 (row 0). */
  scene_material_albedo(s, &s->materials[1], (double[3]){1.5, 0, 0.5}, c);
  CHECK_NEAR(c[0], 1, 1e-12);
  CHECK_NEAR(c[1], 0, 1e-12);
  /* A lat-long map of that image: straight up is row 0 (clamped), along -z
   * u = 1/2, x = 1: the mean of columns 0 and 1. */
  s->env.kind = SCENE_ENV_MAP;
  s->env.image = 0;
  s->env.intensity = 2;
  scene_env_color(s, (double[3]){0, 1, 0}, c);
  CHECK_NEAR(c[0], 2 * 0.5, 1e-9);
  CHECK_NEAR(c[1], 0, 1e-9);
  CHECK_NEAR(c[2], 2, 1e-9);
  scene_free(s);
}

int main(void) {
  test_parse();
  test_shading();
  return gf_test_finish("test_view_shading");
}
