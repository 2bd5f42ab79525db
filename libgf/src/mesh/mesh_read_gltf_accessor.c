/* glTF step 5 (mesh_read_gltf.h): accessors (KHR_mesh_quantization types,
 * sparse substitution) checked against their views and read as binary64. */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_read_gltf.h"

/* ---- 5. Accessors ----------------------------------------------------- */

static int comp_size(int t) {
  switch (t) {
  case 5120:
  case 5121: return 1;
  case 5122:
  case 5123: return 2;
  case 5125:
  case 5126: return 4;
  }
  return 0;
}

static double comp_get(const unsigned char *p, int t, int normalized) {
  switch (t) {
  case 5120: {
    double v = (int8_t)p[0];
    return normalized ? fmax(v / 127.0, -1.0) : v;
  }
  case 5121: return normalized ? p[0] / 255.0 : p[0];
  case 5122: {
    double v = (int16_t)(uint16_t)(p[0] | p[1] << 8);
    return normalized ? fmax(v / 32767.0, -1.0) : v;
  }
  case 5123: {
    double v = (uint16_t)(p[0] | p[1] << 8);
    return normalized ? v / 65535.0 : v;
  }
  case 5125: return rd32(p);
  default: {
    uint32_t u = rd32(p);
    float f;
    memcpy(&f, &u, 4);
    return f;
  }
  }
}

/* Checks accessor k's place in its view; `what` names its use. */
static gf_status check_span(reader *r, const char *path, long long view, size_t offset,
                            size_t stride, size_t count, size_t elem, int csize,
                            const unsigned char **base) {
  const unsigned char *bytes = NULL;
  size_t len = 0;
  gf_status st = gltf_view_bytes(r, view, path, &bytes, &len);
  if (st)
    return st;
  const gf_gltf_view *v = &r->doc->views[view];
  if (stride == 0)
    stride = elem;
  if (stride < elem)
    return gltf_fail(r, GF_ERR_FORMAT, "%s: elements of %zu bytes overlap at byteStride %zu", path,
                     elem, stride);
  if (offset % (size_t)csize || (v->byte_offset + offset) % (size_t)csize)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "%s: byteOffset %zu is not aligned to its %d-byte components", path, offset,
                     csize);
  uint64_t need = (uint64_t)offset + (uint64_t)stride * (count - 1) + elem;
  if (offset > len || need > len)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "%s: %zu elements from byte %zu at stride %zu need %llu bytes; "
                     "bufferViews[%lld] has %zu",
                     path, count, offset, stride, (unsigned long long)need, view, len);
  *base = bytes + offset;
  return GF_OK;
}

/* Reads accessor k as count * components doubles (malloc'd). */
gf_status gltf_read_accessor(reader *r, long long k, size_t limit, double **out, size_t *count,
                             int *components) {
  gf_gltf_doc *d = r->doc;
  char path[64];
  snprintf(path, sizeof path, "accessors[%lld]", k);
  if (k < 0 || (size_t)k >= d->accessor_count)
    return gltf_fail(r, GF_ERR_FORMAT, "%s does not exist (%zu accessors)", path,
                     d->accessor_count);
  const gf_gltf_accessor *a = &d->accessors[k];
  int cs = comp_size(a->component_type);
  if (!cs)
    return gltf_fail(r, GF_ERR_FORMAT, "%s.componentType: %d is not one glTF allows", path,
                     a->component_type);
  if (a->components < 1 || a->components > 4)
    return gltf_fail(r, GF_ERR_UNSUPPORTED, "%s.type: not SCALAR or VEC2..VEC4", path);
  if (a->normalized && a->component_type == 5126)
    return gltf_fail(r, GF_ERR_FORMAT, "%s: a normalized FLOAT accessor", path);
  if (a->count < 1 || a->count > limit)
    return gltf_fail(r, a->count ? GF_ERR_LIMIT : GF_ERR_FORMAT, "%s.count: %zu (must be 1 to %zu)",
                     path, a->count, limit);
  size_t nc = (size_t)a->components, elem = nc * (size_t)cs;
  /* Without a bufferView the data is zeros: a tiny file must not make a huge
   * array (the same bound as for decompression). */
  if (a->view < 0 && a->count > (r->input_size * 64 + ((size_t)16 << 20)) / elem)
    return gltf_fail(r, GF_ERR_LIMIT,
                     "%s.count: %zu elements without a bufferView exceed the limit "
                     "for a file of %zu bytes",
                     path, a->count, r->input_size);
  double *v = calloc(a->count * nc, sizeof *v);
  if (!v)
    return gltf_nomem(r);
  gf_status st = GF_OK;
  if (a->view >= 0) {
    const unsigned char *base;
    size_t stride = (size_t)a->view < d->view_count ? d->views[a->view].byte_stride : 0;
    st = check_span(r, path, a->view, a->byte_offset, stride, a->count, elem, cs, &base);
    if (!st) {
      if (!stride)
        stride = elem;
      for (size_t e = 0; e < a->count; e++)
        for (size_t c = 0; c < nc; c++)
          v[e * nc + c] =
              comp_get(base + e * stride + c * (size_t)cs, a->component_type, a->normalized);
    }
  } else if (a->byte_offset) {
    st = gltf_fail(r, GF_ERR_FORMAT, "%s: byteOffset without a bufferView", path);
  }
  if (!st && a->sparse_count) {
    char sp[96];
    if (a->sparse_count < 1 || (size_t)a->sparse_count > a->count) {
      st = gltf_fail(r, GF_ERR_FORMAT, "%s.sparse.count: %lld (must be 1 to %zu)", path,
                     a->sparse_count, a->count);
      goto done;
    }
    size_t n = (size_t)a->sparse_count;
    int it = a->sparse_indices_type, is = comp_size(it);
    if (it != 5121 && it != 5123 && it != 5125) {
      st = gltf_fail(r, GF_ERR_FORMAT, "%s.sparse.indices.componentType: %d", path, it);
      goto done;
    }
    if (a->sparse_indices_offset < 0 || a->sparse_values_offset < 0) {
      st = gltf_fail(r, GF_ERR_FORMAT, "%s.sparse: a negative byteOffset", path);
      goto done;
    }
    const unsigned char *ib, *vb;
    snprintf(sp, sizeof sp, "%s.sparse.indices", path);
    st = check_span(r, sp, a->sparse_indices_view, (size_t)a->sparse_indices_offset, 0, n,
                    (size_t)is, is, &ib);
    if (st)
      goto done;
    snprintf(sp, sizeof sp, "%s.sparse.values", path);
    st = check_span(r, sp, a->sparse_values_view, (size_t)a->sparse_values_offset, 0, n, elem, cs,
                    &vb);
    if (st)
      goto done;
    double prev = -1;
    for (size_t e = 0; e < n; e++) {
      double idx = comp_get(ib + e * (size_t)is, it, 0);
      if (idx <= prev || idx >= (double)a->count) {
        st = gltf_fail(r, GF_ERR_FORMAT,
                       "%s.sparse.indices: element %zu is %.0f (must increase and "
                       "be below %zu)",
                       path, e, idx, a->count);
        goto done;
      }
      prev = idx;
      for (size_t c = 0; c < nc; c++)
        v[(size_t)idx * nc + c] =
            comp_get(vb + e * elem + c * (size_t)cs, a->component_type, a->normalized);
    }
  }
  if (!st)
    for (size_t e = 0; e < a->count * nc; e++)
      if (!isfinite(v[e])) {
        st = gltf_fail(r, GF_ERR_FORMAT, "%s: element %zu component %zu is not finite", path,
                       e / nc, e % nc);
        break;
      }
done:
  if (st) {
    free(v);
    return st;
  }
  *out = v;
  *count = a->count;
  *components = a->components;
  return GF_OK;
}
