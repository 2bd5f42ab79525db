/* libFuzzer target: every mesh reader, then validation and topology, on
 * arbitrary bytes. The first byte picks a forced format (or sniffing), so
 * each OpenMesh and Draco reader sees every input. */
#include <stddef.h>
#include <stdint.h>

#include "gf/mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  gf_mesh_read_options o = {0};
  o.format = (gf_mesh_format)(data[0] % 6);
  o.max_elements = 1u << 20;
  gf_mesh *m = NULL;
  gf_error err;
  if (gf_mesh_read_memory(data + 1, size - 1, "fuzz", &o, &m, &err) == GF_OK) {
    gf_mesh_defects d;
    gf_mesh_validate(m, &d, &err);
    gf_topology *t = NULL;
    if (gf_mesh_topology(m, &t, &err) == GF_OK && t->component_count > 0) {
      gf_mesh *c = NULL;
      gf_mesh_extract_component(m, t, 0, &c, NULL, &err);
      gf_mesh_free(c);
    }
    gf_topology_free(t);
    gf_mesh_require(m, GF_REQUIRE_BASIC | GF_REQUIRE_MANIFOLD, "fuzz", &err);
  }
  gf_mesh_free(m);
  return 0;
}
