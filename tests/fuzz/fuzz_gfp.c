/* libFuzzer target: the .gfp reader and both decoders on arbitrary bytes. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "gf/pack.h"
#include "gf/trace.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  gf_pack_read_options o = {0};
  o.max_bytes = (uint64_t)64 << 20;
  gf_pack *p = NULL;
  gf_error err;
  if (gf_pack_read_memory(data, size, "fuzz", &o, &p, &err) == GF_OK) {
    gf_gimage *g = NULL;
    if (gf_pack_decode_gimage(p, &g, &err) == GF_OK) gf_gimage_free(g);
    float *uv = NULL;
    if (gf_pack_decode_field(p, &uv, &err) == GF_OK) free(uv);
    gf_tracer *t = NULL;
    if (gf_tracer_from_pack(p, &t, &err) == GF_OK) gf_tracer_free(t);
  }
  gf_pack_free(p);
  return 0;
}
