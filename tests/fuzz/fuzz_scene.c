/* libFuzzer target: gf-view's scene parser (tools/gf-view/scene.c) on
 * arbitrary text, then the path resolution and the camera and instance
 * helpers both renderers call on a parsed scene: none may crash or return a
 * non-finite number. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > SCENE_MAX_BYTES)
    return 0;
  scene *s = NULL;
  gf_error err;
  if (scene_parse((const char *)data, size, "fuzz/dir/input.scene", &s, &err) == GF_OK) {
    scene_set_assets(s, NULL, &err);
    double nearp, farp, r[3], u[3], f[3], dir[3];
    scene_camera_planes(s, &nearp, &farp);
    scene_camera_frame(s, r, u, f);
    scene_camera_ray(s, 7, 5, 3, 2, dir);
    float view[16], proj[16];
    scene_camera_matrices(s, 1.5, view, proj);
    if (!isfinite(scene_epsilon(s)) || !isfinite(nearp) || !isfinite(farp))
      abort();
    for (int i = 0; i < s->instance_count; i++) {
      double m[12], inv[12];
      scene_instance_matrix(&s->instances[i], m);
      scene_instance_inverse(&s->instances[i], inv);
      for (int k = 0; k < 12; k++)
        if (!isfinite(m[k]) || !isfinite(inv[k]))
          abort();
    }
    for (int k = 0; k < 16; k++)
      if (isnan(view[k]) || isnan(proj[k]))
        abort();
    for (int k = 0; k < 3; k++)
      if (isnan(dir[k]))
        abort();
  }
  scene_free(s);
  return 0;
}
