/* libFuzzer target: the .gfp reader and both decoders on arbitrary bytes.
 * Each input is tried twice: as it is, and "repaired" (file size field,
 * stored checksums, raw checksums of stored sections and the header checksum
 * recomputed, formats/gfp.md), so that mutations get past the CRC checks and
 * reach the size checks, the decoders and gf_tracer_from_pack. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gf/pack.h"
#include "gf/trace.h"

static uint32_t rd32(const uint8_t *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static uint64_t rd64(const uint8_t *p) {
  return rd32(p) | (uint64_t)rd32(p + 4) << 32;
}
static void wr32(uint8_t *p, uint32_t v) {
  for (int i = 0; i < 4; i++)
    p[i] = (uint8_t)(v >> (8 * i));
}
static void wr64(uint8_t *p, uint64_t v) {
  for (int i = 0; i < 8; i++)
    p[i] = (uint8_t)(v >> (8 * i));
}

static void repair(uint8_t *d, size_t size) {
  if (size < GF_PACK_HEADER_SIZE)
    return;
  wr64(d + 136, size);
  uint32_t count = rd32(d + 12);
  if (count > GF_PACK_MAX_SECTIONS)
    count = GF_PACK_MAX_SECTIONS;
  size_t table = GF_PACK_HEADER_SIZE + (size_t)count * GF_PACK_SECTION_ENTRY_SIZE;
  if (table > size)
    return;
  for (uint32_t s = 0; s < count; s++) {
    uint8_t *e = d + GF_PACK_HEADER_SIZE + (size_t)s * GF_PACK_SECTION_ENTRY_SIZE;
    uint64_t off = rd64(e + 32), stored = rd64(e + 40);
    if (off > size || stored > size - off)
      continue;
    uint32_t crc = gf_crc32c(0, d + off, (size_t)stored);
    wr32(e + 56, crc);
    if (rd32(e + 8) == GF_PACK_STORED)
      wr32(e + 60, crc);
  }
  uint32_t h = gf_crc32c(0, d, 156);
  h = gf_crc32c(h, d + GF_PACK_HEADER_SIZE, table - GF_PACK_HEADER_SIZE);
  wr32(d + 156, h);
}

static void one(const uint8_t *data, size_t size) {
  gf_pack_read_options o = {0};
  o.max_bytes = (uint64_t)64 << 20;
  gf_pack *p = NULL;
  gf_error err;
  if (gf_pack_read_memory(data, size, "fuzz", &o, &p, &err) == GF_OK) {
    gf_gimage *g = NULL;
    if (gf_pack_decode_gimage(p, &g, &err) == GF_OK)
      gf_gimage_free(g);
    float *uv = NULL;
    if (gf_pack_decode_field(p, &uv, &err) == GF_OK)
      free(uv);
    gf_tracer *t = NULL;
    if (gf_tracer_from_pack(p, &t, &err) == GF_OK) {
      /* One lookup of each mode through the box's centre. */
      gf_tracer_info info;
      gf_tracer_get_info(t, &info);
      gf_trace_ray r;
      memset(&r, 0, sizeof r);
      for (int k = 0; k < 3; k++) {
        r.origin[k] = info.box_min[k] - (info.box_max[k] - info.box_min[k]);
        r.direction[k] = info.box_max[k] - info.box_min[k];
      }
      gf_trace_hit h;
      for (int m = 0; m < 3; m++)
        gf_tracer_trace(t, &r, (gf_lookup)m, &h);
      gf_tracer_free(t);
    }
  }
  gf_pack_free(p);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  one(data, size);
  uint8_t *copy = malloc(size ? size : 1);
  if (!copy)
    return 0;
  memcpy(copy, data, size);
  repair(copy, size);
  if (size < GF_PACK_HEADER_SIZE || memcmp(copy, data, size) != 0)
    one(copy, size);
  free(copy);
  return 0;
}
