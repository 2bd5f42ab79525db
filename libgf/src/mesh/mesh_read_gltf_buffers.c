/* glTF steps 3 and 4 (mesh_read_gltf.h): buffers from the BIN chunk, data:
 * URIs and files beside the .gltf; buffer views, with EXT_meshopt_compression
 * decoded on first use. */
#define _DEFAULT_SOURCE /* realpath */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <meshoptimizer.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_read_gltf.h"

/* ---- 3. The buffers --------------------------------------------------- */

static int b64(int c) {
  if (c >= 'A' && c <= 'Z')
    return c - 'A';
  if (c >= 'a' && c <= 'z')
    return c - 'a' + 26;
  if (c >= '0' && c <= '9')
    return c - '0' + 52;
  if (c == '+' || c == '-')
    return 62;
  if (c == '/' || c == '_')
    return 63;
  return -1;
}

/* The bytes of a base64 data: URI (*out malloc'd); what[i] names it. */
static gf_status data_uri_bytes(reader *r, const char *what, size_t i, const char *u,
                                unsigned char **out, size_t *len) {
  const char *comma = strchr(u, ',');
  if (!comma || comma - u < 12 || memcmp(comma - 7, ";base64", 7) != 0)
    return gltf_fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: a data: URI that is not base64", what, i);
  const char *p = comma + 1;
  size_t n = strlen(p);
  while (n && p[n - 1] == '=')
    n--;
  size_t bytes = n / 4 * 3 + (n % 4 ? n % 4 - 1 : 0);
  if (n % 4 == 1)
    return gltf_fail(r, GF_ERR_FORMAT, "%s[%zu].uri: truncated base64", what, i);
  unsigned char *d = malloc(bytes ? bytes : 1);
  if (!d)
    return gltf_nomem(r);
  size_t w = 0;
  uint32_t acc = 0;
  int bits = 0;
  for (size_t k = 0; k < n; k++) {
    int v = b64((unsigned char)p[k]);
    if (v < 0) {
      free(d);
      return gltf_fail(r, GF_ERR_FORMAT, "%s[%zu].uri: character %zu is not base64", what, i,
                       (size_t)(p + k - u));
    }
    acc = acc << 6 | (uint32_t)v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      d[w++] = (unsigned char)(acc >> bits);
    }
  }
  *out = d;
  *len = bytes;
  return GF_OK;
}

static gf_status load_data_uri(reader *r, size_t i, buffer *b) {
  unsigned char *d = NULL;
  size_t bytes = 0;
  gf_status st = data_uri_bytes(r, "buffers", i, b->uri, &d, &bytes);
  if (st)
    return st;
  b->owned = d;
  if (bytes < b->byte_length)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "buffers[%zu]: the data: URI holds %zu bytes, byteLength says %zu", i, bytes,
                     b->byte_length);
  b->data = d;
  return GF_OK;
}

/* The URI rules: a relative path of '/'-separated segments, percent-decoded,
 * that stays inside the folder; no scheme, no query, no backslash. */
static gf_status resolve_uri(reader *r, size_t i, const char *what, const char *uri, char **path) {
  size_t n = strlen(uri);
  if (n == 0)
    return gltf_fail(r, GF_ERR_FORMAT, "%s[%zu].uri: empty", what, i);
  if (uri[0] == '/')
    return gltf_fail(r, GF_ERR_UNSUPPORTED,
                     "%s[%zu].uri: '%.100s' is an absolute path (only files "
                     "inside the glTF's folder are read)",
                     what, i, uri);
  for (size_t k = 0; k < n; k++) {
    unsigned char c = (unsigned char)uri[k];
    if (c == ':')
      return gltf_fail(r, GF_ERR_UNSUPPORTED,
                       "%s[%zu].uri: '%.100s' has a URI scheme (only data: "
                       "URIs and relative paths are read)",
                       what, i, uri);
    if (c == '\\' || c == '?' || c == '#' || c < 0x20)
      return gltf_fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s' is not a plain relative path",
                       what, i, uri);
  }
  char *dec = malloc(n + 1);
  if (!dec)
    return gltf_nomem(r);
  size_t w = 0;
  for (size_t k = 0; k < n; k++) {
    if (uri[k] != '%') {
      dec[w++] = uri[k];
      continue;
    }
    int h1 = k + 2 < n ? gltf_hexval((unsigned char)uri[k + 1]) : -1;
    int h2 = h1 >= 0 ? gltf_hexval((unsigned char)uri[k + 2]) : -1;
    if (h1 < 0 || h2 < 0 || (h1 == 0 && h2 == 0) || (h1 == 2 && h2 == 15) ||
        (h1 == 5 && h2 == 12)) {
      free(dec);
      return gltf_fail(r, GF_ERR_UNSUPPORTED,
                       "%s[%zu].uri: '%.100s': an invalid or refused %%-escape", what, i, uri);
    }
    dec[w++] = (char)(h1 * 16 + h2);
    k += 2;
  }
  dec[w] = 0;
  long depth = 0;
  for (const char *s = dec; *s;) {
    const char *e = strchr(s, '/');
    size_t l = e ? (size_t)(e - s) : strlen(s);
    if (l == 2 && s[0] == '.' && s[1] == '.') {
      if (--depth < 0) {
        free(dec);
        return gltf_fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s' leaves the glTF's folder",
                         what, i, uri);
      }
    } else if (l && !(l == 1 && s[0] == '.')) {
      depth++;
    }
    s += l + (e ? 1 : 0);
  }
  if (!r->dir) {
    free(dec);
    return gltf_fail(r, GF_ERR_UNSUPPORTED,
                     "%s[%zu].uri: '%.100s': external files are read only "
                     "when the glTF is read from a file",
                     what, i, uri);
  }
  size_t dl = strlen(r->dir);
  char *full = malloc(dl + w + 2);
  if (!full) {
    free(dec);
    return gltf_nomem(r);
  }
  memcpy(full, r->dir, dl);
  full[dl] = '/';
  memcpy(full + dl + 1, dec, w + 1);
  free(dec);
  /* Symbolic links must not lead out of the folder either. */
  char *real_dir = realpath(r->dir, NULL), *real = realpath(full, NULL);
  if (!real_dir || !real) {
    int e = errno;
    free(real_dir);
    free(real);
    gf_status st =
        gltf_fail(r, GF_ERR_IO, "%s[%zu].uri: cannot open '%s': %s", what, i, full, strerror(e));
    free(full);
    return st;
  }
  size_t rl = strlen(real_dir);
  int inside = strncmp(real, real_dir, rl) == 0 && (real[rl] == '/' || rl == 1);
  free(real_dir);
  free(real);
  if (!inside) {
    gf_status st = gltf_fail(r, GF_ERR_UNSUPPORTED,
                             "%s[%zu].uri: '%.100s' leads out of the glTF's folder", what, i, uri);
    free(full);
    return st;
  }
  *path = full;
  return GF_OK;
}

/* The bytes of the file a relative URI names (resolve_uri's rules), at
 * most `limit` of them (*data malloc'd). */
static gf_status file_bytes(reader *r, const char *what, size_t i, const char *uri, size_t limit,
                            void **data, size_t *size) {
  char *path = NULL;
  gf_status st = resolve_uri(r, i, what, uri, &path);
  if (st)
    return st;
  gf_error e2;
  st = gf_read_file(path, limit, data, size, &e2);
  free(path);
  if (st)
    return gltf_fail(r, st, "%s[%zu]: %s", what, i, e2.message);
  return GF_OK;
}

gf_status gltf_uri_bytes(reader *r, const char *what, size_t i, const char *uri,
                         unsigned char **out, size_t *len) {
  *out = NULL;
  *len = 0;
  if (strncmp(uri, "data:", 5) == 0)
    return data_uri_bytes(r, what, i, uri, out, len);
  void *data = NULL;
  gf_status st = file_bytes(r, what, i, uri, r->max_bytes, &data, len);
  *out = data;
  return st;
}

gf_status gltf_load_buffers(reader *r) {
  size_t external = 0;
  for (size_t i = 0; i < r->buffer_count; i++) {
    buffer *b = &r->buffers[i];
    if (!b->has_uri) {
      if (i == 0 && r->is_glb && r->bin) {
        if (b->byte_length > r->bin_size)
          return gltf_fail(r, GF_ERR_FORMAT,
                           "buffers[0]: byteLength %zu exceeds the BIN chunk's %zu "
                           "bytes",
                           b->byte_length, r->bin_size);
        b->data = r->bin;
      }
      continue; /* no data: allowed only as EXT_meshopt_compression's fallback */
    }
    if (strncmp(b->uri, "data:", 5) == 0) {
      gf_status st = load_data_uri(r, i, b);
      if (st)
        return st;
      continue;
    }
    if (external >= r->max_bytes)
      return gltf_fail(r, GF_ERR_LIMIT, "buffers[%zu]: the buffers exceed the limit of %zu bytes",
                       i, r->max_bytes);
    void *data = NULL;
    size_t size = 0;
    gf_status st = file_bytes(r, "buffers", i, b->uri, r->max_bytes - external, &data, &size);
    if (st)
      return st;
    external += size;
    b->owned = data;
    if (size < b->byte_length)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "buffers[%zu]: '%.100s' holds %zu bytes, byteLength says %zu", i, b->uri,
                       size, b->byte_length);
    b->data = data;
  }
  return GF_OK;
}

/* ---- 4. Buffer views -------------------------------------------------- */

gf_status gltf_check_views(reader *r) {
  gf_gltf_doc *d = r->doc;
  for (size_t i = 0; i < d->view_count; i++) {
    const gf_gltf_view *v = &d->views[i];
    if (v->buffer < 0 || (size_t)v->buffer >= r->buffer_count)
      return gltf_fail(r, GF_ERR_FORMAT, "bufferViews[%zu].buffer: %lld names no buffer (%zu)", i,
                       v->buffer, r->buffer_count);
    const buffer *b = &r->buffers[v->buffer];
    if (v->byte_length == 0 || v->byte_offset > b->byte_length ||
        v->byte_length > b->byte_length - v->byte_offset)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "bufferViews[%zu]: bytes %zu to %zu lie outside buffers[%lld] (%zu bytes)",
                       i, v->byte_offset, v->byte_offset + v->byte_length, v->buffer,
                       b->byte_length);
    if (v->byte_stride && (v->byte_stride < 4 || v->byte_stride > 252 || v->byte_stride % 4))
      return gltf_fail(r, GF_ERR_FORMAT,
                       "bufferViews[%zu].byteStride: %zu (must be 4 to 252, a "
                       "multiple of 4)",
                       i, v->byte_stride);
    if (!v->has_meshopt)
      continue;
    const gf_gltf_meshopt *m = &v->meshopt;
    if (m->buffer < 0 || (size_t)m->buffer >= r->buffer_count || !r->buffers[m->buffer].data)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "bufferViews[%zu].extensions.EXT_meshopt_compression.buffer: "
                       "%lld names no buffer with data",
                       i, m->buffer);
    const buffer *mb = &r->buffers[m->buffer];
    if (m->byte_length == 0 || m->byte_offset > mb->byte_length ||
        m->byte_length > mb->byte_length - m->byte_offset)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "bufferViews[%zu].extensions.EXT_meshopt_compression: bytes "
                       "%zu to %zu lie outside buffers[%lld] (%zu bytes)",
                       i, m->byte_offset, m->byte_offset + m->byte_length, m->buffer,
                       mb->byte_length);
    int ok = m->mode >= 0 && m->filter >= 0 && m->count >= 1 && m->count <= (size_t)1 << 32 &&
             m->byte_stride >= 1 && m->byte_stride <= 256;
    if (ok && m->mode == 0)
      ok = m->byte_stride % 4 == 0 &&
           (m->filter == 0 || (m->filter == 1 && (m->byte_stride == 4 || m->byte_stride == 8)) ||
            (m->filter == 2 && m->byte_stride == 8) || (m->filter == 3));
    else if (ok)
      ok = (m->byte_stride == 2 || m->byte_stride == 4) && m->filter == 0 &&
           (m->mode != 1 || m->count % 3 == 0);
    if (!ok)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "bufferViews[%zu].extensions.EXT_meshopt_compression: an "
                       "invalid mode, filter, count or byteStride",
                       i);
    if ((uint64_t)m->count * m->byte_stride > v->byte_length)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "bufferViews[%zu].extensions.EXT_meshopt_compression: %zu "
                       "elements of %zu bytes exceed the view's %zu bytes",
                       i, m->count, m->byte_stride, v->byte_length);
  }
  return GF_OK;
}

/* The bytes of view i (decoding EXT_meshopt_compression on first use). */
gf_status gltf_view_bytes(reader *r, long long i, const char *user, const unsigned char **out,
                          size_t *len) {
  gf_gltf_doc *d = r->doc;
  if (i < 0 || (size_t)i >= d->view_count)
    return gltf_fail(r, GF_ERR_FORMAT, "%s: bufferView %lld does not exist (%zu)", user, i,
                     d->view_count);
  const gf_gltf_view *v = &d->views[i];
  *len = v->byte_length;
  if (!v->has_meshopt) {
    const buffer *b = &r->buffers[v->buffer];
    if (!b->data)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "%s: bufferViews[%lld] lies in buffers[%lld], which has no "
                       "data (no uri, and not the GLB BIN chunk)",
                       user, i, v->buffer);
    *out = b->data + v->byte_offset;
    return GF_OK;
  }
  if (!r->decoded[i]) {
    const gf_gltf_meshopt *m = &v->meshopt;
    size_t bytes = m->count * m->byte_stride;
    /* A bound on expansion: compressed streams shrink real data well under
     * 1:64; an absurd count in a tiny file is refused, not allocated. */
    size_t limit = r->input_size * 64 + ((size_t)16 << 20);
    if (bytes > limit - r->decoded_bytes || bytes > r->max_bytes)
      return gltf_fail(r, GF_ERR_LIMIT,
                       "bufferViews[%lld]: %zu decompressed bytes exceed the limit "
                       "(64 times the input)",
                       i, bytes);
    unsigned char *dst = calloc(v->byte_length, 1);
    if (!dst)
      return gltf_nomem(r);
    const unsigned char *src = r->buffers[m->buffer].data + m->byte_offset;
    int rc;
    if (m->mode == 0)
      rc = meshopt_decodeVertexBuffer(dst, m->count, m->byte_stride, src, m->byte_length);
    else if (m->mode == 1)
      rc = meshopt_decodeIndexBuffer(dst, m->count, m->byte_stride, src, m->byte_length);
    else
      rc = meshopt_decodeIndexSequence(dst, m->count, m->byte_stride, src, m->byte_length);
    if (rc != 0) {
      free(dst);
      return gltf_fail(r, GF_ERR_FORMAT,
                       "bufferViews[%lld]: the meshopt %s stream is corrupt (code "
                       "%d)",
                       i, m->mode == 0 ? "vertex" : "index", rc);
    }
    if (m->filter == 1)
      meshopt_decodeFilterOct(dst, m->count, m->byte_stride);
    else if (m->filter == 2)
      meshopt_decodeFilterQuat(dst, m->count, m->byte_stride);
    else if (m->filter == 3)
      meshopt_decodeFilterExp(dst, m->count, m->byte_stride);
    r->decoded[i] = dst;
    r->decoded_bytes += bytes;
  }
  *out = r->decoded[i];
  return GF_OK;
}
