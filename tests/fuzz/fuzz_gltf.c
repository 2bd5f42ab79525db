/* libFuzzer target: the glTF reader (.gltf and .glb) on arbitrary bytes,
 * then validation. The first byte picks the mesh selector: the default
 * scene, or mesh 0 or 1. Only data: URIs and the BIN chunk can be read from
 * memory, so no input reaches a file. */
#include <stddef.h>
#include <stdint.h>

#include "gf/mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  static const char *const pick[3] = {NULL, "0", "1"};
  gf_mesh_read_options o = {0};
  o.format = GF_MESH_FORMAT_GLTF;
  o.max_elements = 1u << 20;
  o.max_bytes = 1u << 24;
  o.mesh = pick[data[0] % 3];
  gf_mesh *m = NULL;
  gf_error err;
  if (gf_mesh_read_memory(data + 1, size - 1, "fuzz", &o, &m, &err) == GF_OK) {
    gf_mesh_defects d;
    gf_mesh_validate(m, &d, &err);
  }
  gf_mesh_free(m);
  return 0;
}
