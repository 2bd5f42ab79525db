/* libFuzzer target: the geometry-image EXR reader on arbitrary bytes. */
#include <stddef.h>
#include <stdint.h>

#include "gf/gimage.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  gf_gimage *g = NULL;
  gf_error err;
  if (gf_gimage_read_memory(data, size, "fuzz", &g, &err) == GF_OK) gf_gimage_update_bounds(g);
  gf_gimage_free(g);
  return 0;
}
