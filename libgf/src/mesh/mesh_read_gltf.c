/* glTF 2.0 input (.gltf and .glb): the checks between an untrusted file and
 * the mesh (formats/mesh.md, section "glTF 2.0").
 *
 * The steps, each one function:
 *   1. glb_split      the GLB container: header, JSON chunk, BIN chunk;
 *   2. json_buffers   a strict scan of the JSON that finds every buffer's
 *                     "uri" and "byteLength" and rewrites them so that
 *                     tinygltf (mesh_io_gltf.cpp) parses the structure but
 *                     never reads a byte of data;
 *   3. load_buffers   each buffer's bytes: the BIN chunk, a data: URI, or a
 *                     relative file inside the .gltf's own folder (absolute
 *                     paths, "..", symbolic links out of it and URI schemes
 *                     are refused);
 *   4. check_views    every buffer view and EXT_meshopt_compression source
 *                     against its buffer;
 *   5. read_accessor  an accessor's offset, stride, count and type against
 *                     its view (and its sparse substitution), then every
 *                     element as binary64, non-finite values refused;
 *   6. add_primitive  a primitive's attributes, indices and mode as
 *                     triangles, transformed by its node's world matrix and
 *                     merged by position into the output mesh.
 * Every message is "FILE: JSON-PATH: problem", e.g. "a.gltf: accessors[3]:
 * ...".
 */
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
#include "mesh_io_gltf.h"

#define MAX_DEPTH 64

/* ---- Sniffing --------------------------------------------------------- */

int gf__gltf_sniff(const void *data, size_t size) {
  const unsigned char *d = data;
  if (size >= 12 && memcmp(d, "glTF", 4) == 0)
    return 1;
  size_t i = 0;
  if (size >= 3 && d[0] == 0xEF && d[1] == 0xBB && d[2] == 0xBF)
    i = 3;
  while (i < size && (d[i] == ' ' || d[i] == '\t' || d[i] == '\r' || d[i] == '\n'))
    i++;
  if (i >= size || d[i] != '{')
    return 0;
  size_t limit = size < 65536 ? size : 65536;
  for (size_t k = i; k + 7 <= limit; k++)
    if (memcmp(d + k, "\"asset\"", 7) == 0)
      return 1;
  return 0;
}

/* ---- Shared state ----------------------------------------------------- */

typedef struct buffer {
  size_t byte_length;     /* as declared */
  const unsigned char *data; /* byte_length bytes, or NULL: no data */
  void *owned;            /* malloc'd storage behind data, if ours */
  int has_uri;
  char *uri;              /* JSON-unescaped */
  size_t uri_at, uri_end; /* the uri string token, in the JSON */
  size_t length_at, length_end;
  size_t object_at;       /* just after the object's '{' */
} buffer;

typedef struct reader {
  const char *name;
  const char *dir;
  gf_error *err;
  size_t max_elements, max_bytes, input_size;
  size_t decoded_bytes; /* meshopt output so far, bounded */
  const unsigned char *bin;
  size_t bin_size;
  int is_glb;
  buffer *buffers;
  size_t buffer_count;
  /* Every primitive's "indices", from the scan (tinygltf refuses an indices
   * accessor without a bufferView, which KHR_draco_mesh_compression uses, so
   * the key is renamed before it parses and the value taken from here). */
  struct scanned_prim {
    size_t mesh, prim;
    long long indices;
    size_t key_at; /* the key's opening quote */
  } *prims;
  size_t prim_count, prim_cap;
  size_t mesh_count;
  /* "images" is renamed too: gf decodes no image, and tinygltf would decode
   * data: URIs and index the (stand-in) buffers for bufferView images. */
  size_t images_key_at, image_count;
  gf_gltf_doc *doc;
  unsigned char **decoded; /* per view: meshopt output, or NULL */
  /* The output, grown as primitives are added. */
  double *pos;
  double *uv;
  float *nrm, *col;
  uint32_t *faces;
  size_t nv, nf, cap_v, cap_f;
  int want_uv, want_nrm, want_col;
  int keep_vertices; /* no merging by position */
  size_t uv_conflicts;
  /* Position hash for merging within one mesh instance. */
  uint32_t *hash;
  size_t hash_cap, hash_first; /* holds vertices hash_first.. only */
} reader;

static gf_status fail(reader *r, gf_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#include <stdarg.h>
static gf_status fail(reader *r, gf_status st, const char *fmt, ...) {
  char msg[768];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return gf_error_set(r->err, st, "%s: %s", r->name, msg);
}

static gf_status nomem(reader *r) {
  return fail(r, GF_ERR_NOMEM, "out of memory");
}

static uint32_t rd32(const unsigned char *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* ---- 1. The GLB container --------------------------------------------- */

static gf_status glb_split(reader *r, const unsigned char *d, size_t size, const char **json,
                           size_t *json_size) {
  if (size < 20)
    return fail(r, GF_ERR_FORMAT, "byte 0: a GLB file of %zu bytes is shorter than its headers",
                size);
  uint32_t version = rd32(d + 4), length = rd32(d + 8);
  if (version != 2)
    return fail(r, GF_ERR_UNSUPPORTED, "byte 4: GLB version %u (only 2 is read)", version);
  if (length != size)
    return fail(r, GF_ERR_FORMAT, "byte 8: the GLB header says %u bytes, the file has %zu",
                length, size);
  uint32_t jlen = rd32(d + 12), jtype = rd32(d + 16);
  if (jtype != 0x4E4F534Au)
    return fail(r, GF_ERR_FORMAT, "byte 16: the first GLB chunk is not JSON");
  if (jlen == 0 || (uint64_t)jlen > size - 20)
    return fail(r, GF_ERR_FORMAT, "byte 12: JSON chunk of %u bytes runs past the end (%zu)", jlen,
                size);
  *json = (const char *)d + 20;
  *json_size = jlen;
  size_t at = 20 + (size_t)jlen;
  at = (at + 3) & ~(size_t)3;
  int chunk = 1;
  while (at < size) {
    if (size - at < 8)
      return fail(r, GF_ERR_FORMAT, "byte %zu: a truncated GLB chunk header", at);
    uint32_t clen = rd32(d + at), ctype = rd32(d + at + 4);
    if ((uint64_t)clen > size - at - 8)
      return fail(r, GF_ERR_FORMAT, "byte %zu: GLB chunk %d of %u bytes runs past the end", at,
                  chunk, clen);
    if (ctype == 0x004E4942u) {
      if (chunk != 1)
        return fail(r, GF_ERR_FORMAT, "byte %zu: a BIN chunk that is not the second chunk", at);
      r->bin = d + at + 8;
      r->bin_size = clen;
    }
    /* other chunk types: ignored, as the specification asks */
    at = (at + 8 + clen + 3) & ~(size_t)3;
    chunk++;
  }
  return GF_OK;
}

/* ---- 2. The JSON scan ------------------------------------------------- */

typedef struct json {
  reader *r;
  const char *s;
  size_t n, at;
} json;

static gf_status json_fail(json *j, const char *what) {
  return fail(j->r, GF_ERR_FORMAT, "JSON byte %zu: %s", j->at, what);
}

static void json_ws(json *j) {
  while (j->at < j->n && (j->s[j->at] == ' ' || j->s[j->at] == '\t' || j->s[j->at] == '\n' ||
                          j->s[j->at] == '\r'))
    j->at++;
}

static int hexval(int c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

/* A string token at j->at; *out (when non-NULL) gets its malloc'd UTF-8
 * value (embedded NULs refused). */
static gf_status json_string(json *j, char **out) {
  if (j->at >= j->n || j->s[j->at] != '"')
    return json_fail(j, "a string expected");
  size_t start = ++j->at;
  char *buf = NULL;
  size_t len = 0;
  if (out) {
    buf = malloc(j->n - start + 1);
    if (!buf)
      return nomem(j->r);
  }
  while (j->at < j->n && j->s[j->at] != '"') {
    unsigned char c = (unsigned char)j->s[j->at];
    if (c < 0x20) {
      free(buf);
      return json_fail(j, "a control character in a string");
    }
    if (c != '\\') {
      if (buf)
        buf[len++] = (char)c;
      j->at++;
      continue;
    }
    if (j->at + 1 >= j->n) {
      free(buf);
      return json_fail(j, "a string runs past the end");
    }
    char e = j->s[j->at + 1];
    j->at += 2;
    const char *simple = strchr("\"\\/bfnrt", e);
    if (e && simple) {
      static const char map[] = "\"\\/\b\f\n\r\t";
      if (buf)
        buf[len++] = map[simple - "\"\\/bfnrt"];
      continue;
    }
    if (e != 'u' || j->at + 4 > j->n) {
      free(buf);
      return json_fail(j, "an invalid escape in a string");
    }
    unsigned cp = 0;
    for (int k = 0; k < 4; k++) {
      int h = hexval((unsigned char)j->s[j->at + (size_t)k]);
      if (h < 0) {
        free(buf);
        return json_fail(j, "an invalid \\u escape");
      }
      cp = cp << 4 | (unsigned)h;
    }
    j->at += 4;
    if (cp == 0) {
      free(buf);
      return json_fail(j, "a \\u0000 in a string");
    }
    if (buf) { /* surrogates are passed through as three bytes each */
      if (cp < 0x80) {
        buf[len++] = (char)cp;
      } else if (cp < 0x800) {
        buf[len++] = (char)(0xC0 | cp >> 6);
        buf[len++] = (char)(0x80 | (cp & 63));
      } else {
        buf[len++] = (char)(0xE0 | cp >> 12);
        buf[len++] = (char)(0x80 | (cp >> 6 & 63));
        buf[len++] = (char)(0x80 | (cp & 63));
      }
    }
  }
  if (j->at >= j->n) {
    free(buf);
    return json_fail(j, "a string runs past the end");
  }
  j->at++;
  if (out) {
    buf[len] = 0;
    *out = buf;
  }
  return GF_OK;
}

static gf_status json_value(json *j, int depth);

static gf_status json_number(json *j) {
  size_t s = j->at;
  if (j->at < j->n && j->s[j->at] == '-')
    j->at++;
  size_t d = j->at;
  while (j->at < j->n && isdigit((unsigned char)j->s[j->at]))
    j->at++;
  if (j->at == d || (j->s[d] == '0' && j->at - d > 1))
    return json_fail(j, "an invalid number");
  if (j->at < j->n && j->s[j->at] == '.') {
    size_t f = ++j->at;
    while (j->at < j->n && isdigit((unsigned char)j->s[j->at]))
      j->at++;
    if (j->at == f)
      return json_fail(j, "an invalid number");
  }
  if (j->at < j->n && (j->s[j->at] == 'e' || j->s[j->at] == 'E')) {
    j->at++;
    if (j->at < j->n && (j->s[j->at] == '+' || j->s[j->at] == '-'))
      j->at++;
    size_t f = j->at;
    while (j->at < j->n && isdigit((unsigned char)j->s[j->at]))
      j->at++;
    if (j->at == f)
      return json_fail(j, "an invalid number");
  }
  (void)s;
  return GF_OK;
}

/* Walks an object; for each member calls `member` (when non-NULL) with the
 * key and j->at on the value, which it must consume; otherwise skips it. */
typedef gf_status (*member_fn)(json *j, const char *key, size_t key_len, int has_escape,
                               void *user, int depth);

static gf_status json_object(json *j, int depth, member_fn member, void *user) {
  if (depth > MAX_DEPTH)
    return json_fail(j, "nested more than 64 deep");
  j->at++; /* '{' */
  json_ws(j);
  if (j->at < j->n && j->s[j->at] == '}') {
    j->at++;
    return GF_OK;
  }
  for (;;) {
    json_ws(j);
    size_t k0 = j->at + 1;
    gf_status st = json_string(j, NULL);
    if (st)
      return st;
    size_t klen = j->at - 1 - k0;
    int esc = memchr(j->s + k0, '\\', klen) != NULL;
    json_ws(j);
    if (j->at >= j->n || j->s[j->at] != ':')
      return json_fail(j, "':' expected");
    j->at++;
    json_ws(j);
    st = member ? member(j, j->s + k0, klen, esc, user, depth) : json_value(j, depth + 1);
    if (st)
      return st;
    json_ws(j);
    if (j->at < j->n && j->s[j->at] == ',') {
      j->at++;
      continue;
    }
    if (j->at < j->n && j->s[j->at] == '}') {
      j->at++;
      return GF_OK;
    }
    return json_fail(j, "',' or '}' expected");
  }
}

static gf_status json_value(json *j, int depth) {
  if (depth > MAX_DEPTH)
    return json_fail(j, "nested more than 64 deep");
  json_ws(j);
  if (j->at >= j->n)
    return json_fail(j, "a value expected");
  char c = j->s[j->at];
  if (c == '{')
    return json_object(j, depth, NULL, NULL);
  if (c == '[') {
    j->at++;
    json_ws(j);
    if (j->at < j->n && j->s[j->at] == ']') {
      j->at++;
      return GF_OK;
    }
    for (;;) {
      gf_status st = json_value(j, depth + 1);
      if (st)
        return st;
      json_ws(j);
      if (j->at < j->n && j->s[j->at] == ',') {
        j->at++;
        continue;
      }
      if (j->at < j->n && j->s[j->at] == ']') {
        j->at++;
        return GF_OK;
      }
      return json_fail(j, "',' or ']' expected");
    }
  }
  if (c == '"')
    return json_string(j, NULL);
  if (c == '-' || isdigit((unsigned char)c))
    return json_number(j);
  static const char *const lit[] = {"true", "false", "null"};
  for (int i = 0; i < 3; i++) {
    size_t l = strlen(lit[i]);
    if (j->n - j->at >= l && memcmp(j->s + j->at, lit[i], l) == 0) {
      j->at += l;
      return GF_OK;
    }
  }
  return json_fail(j, "an invalid value");
}

typedef struct scan_state {
  size_t index;
  int seen_buffers, seen_meshes;
} scan_state;

static int key_is(const char *k, size_t n, const char *s) {
  return strlen(s) == n && memcmp(k, s, n) == 0;
}

static gf_status buffer_member(json *j, const char *key, size_t klen, int esc, void *user,
                               int depth) {
  reader *r = j->r;
  buffer *b = &r->buffers[*(size_t *)user];
  if (esc)
    return json_fail(j, "an escaped key in a buffer object");
  if (key_is(key, klen, "uri")) {
    if (b->has_uri)
      return fail(r, GF_ERR_FORMAT, "buffers[%zu]: two \"uri\" members", *(size_t *)user);
    b->has_uri = 1;
    b->uri_at = j->at;
    gf_status st = json_string(j, &b->uri);
    if (st)
      return st;
    b->uri_end = j->at;
    return GF_OK;
  }
  if (key_is(key, klen, "byteLength")) {
    if (b->length_end)
      return fail(r, GF_ERR_FORMAT, "buffers[%zu]: two \"byteLength\" members", *(size_t *)user);
    b->length_at = j->at;
    gf_status st = json_number(j);
    if (st)
      return st;
    b->length_end = j->at;
    uint64_t v = 0;
    for (size_t i = b->length_at; i < b->length_end; i++) {
      char c = j->s[i];
      if (!isdigit((unsigned char)c) || v > (UINT64_MAX - 9) / 10)
        return fail(r, GF_ERR_FORMAT, "buffers[%zu].byteLength: not a non-negative integer",
                    *(size_t *)user);
      v = v * 10 + (uint64_t)(c - '0');
    }
    if (v < 1 || v > (uint64_t)SIZE_MAX / 2)
      return fail(r, GF_ERR_FORMAT, "buffers[%zu].byteLength: %llu is out of range",
                  *(size_t *)user, (unsigned long long)v);
    b->byte_length = (size_t)v;
    return GF_OK;
  }
  return json_value(j, depth + 1);
}

static int grow(void **p, size_t *cap, size_t need, size_t elem);

/* Calls begin (when non-NULL) and then json_object(member) on each element
 * of an array of objects. */
typedef gf_status (*begin_fn)(json *j, void *user, size_t index);

static gf_status json_objects(json *j, int depth, const char *what, begin_fn begin,
                              member_fn member, void *user) {
  if (depth > MAX_DEPTH)
    return json_fail(j, "nested more than 64 deep");
  if (j->at >= j->n || j->s[j->at] != '[')
    return fail(j->r, GF_ERR_FORMAT, "%s: not an array", what);
  j->at++;
  json_ws(j);
  if (j->at < j->n && j->s[j->at] == ']') {
    j->at++;
    return GF_OK;
  }
  for (size_t index = 0;; index++) {
    json_ws(j);
    if (j->at >= j->n || j->s[j->at] != '{')
      return fail(j->r, GF_ERR_FORMAT, "%s[%zu]: not an object", what, index);
    gf_status st = begin ? begin(j, user, index) : GF_OK;
    if (!st)
      st = json_object(j, depth + 1, member, user);
    if (st)
      return st;
    json_ws(j);
    if (j->at < j->n && j->s[j->at] == ',') {
      j->at++;
      continue;
    }
    if (j->at < j->n && j->s[j->at] == ']') {
      j->at++;
      return GF_OK;
    }
    return json_fail(j, "',' or ']' expected");
  }
}

typedef struct mesh_scan {
  size_t mesh, prim;
  int seen_primitives;
} mesh_scan;

static gf_status prim_begin(json *j, void *user, size_t index) {
  reader *r = j->r;
  mesh_scan *ms = user;
  ms->prim = index;
  if (!grow((void **)&r->prims, &r->prim_cap, r->prim_count + 1, sizeof *r->prims))
    return nomem(r);
  struct scanned_prim *p = &r->prims[r->prim_count++];
  p->mesh = ms->mesh;
  p->prim = index;
  p->indices = -1;
  p->key_at = 0;
  return GF_OK;
}

static gf_status prim_member(json *j, const char *key, size_t klen, int esc, void *user,
                             int depth) {
  reader *r = j->r;
  mesh_scan *ms = user;
  struct scanned_prim *p = &r->prims[r->prim_count - 1];
  if (esc || !key_is(key, klen, "indices"))
    return json_value(j, depth + 1);
  if (p->key_at)
    return fail(r, GF_ERR_FORMAT, "meshes[%zu].primitives[%zu]: two \"indices\" members",
                ms->mesh, ms->prim);
  p->key_at = (size_t)(key - j->s) - 1;
  size_t at = j->at;
  gf_status st = json_number(j);
  long long v = 0;
  for (size_t i = at; !st && i < j->at; i++) {
    if (!isdigit((unsigned char)j->s[i]) || v > 1000000000000LL)
      st = GF_ERR_FORMAT;
    else
      v = v * 10 + (j->s[i] - '0');
  }
  if (st)
    return fail(r, GF_ERR_FORMAT, "meshes[%zu].primitives[%zu].indices: not an accessor index",
                ms->mesh, ms->prim);
  p->indices = v;
  return GF_OK;
}

static gf_status mesh_begin(json *j, void *user, size_t index) {
  mesh_scan *ms = user;
  ms->mesh = index;
  ms->seen_primitives = 0;
  j->r->mesh_count = index + 1;
  return GF_OK;
}

static gf_status mesh_member(json *j, const char *key, size_t klen, int esc, void *user,
                             int depth) {
  mesh_scan *ms = user;
  if (esc || !key_is(key, klen, "primitives"))
    return json_value(j, depth + 1);
  if (ms->seen_primitives)
    return fail(j->r, GF_ERR_FORMAT, "meshes[%zu]: two \"primitives\" members", ms->mesh);
  ms->seen_primitives = 1;
  char what[48];
  snprintf(what, sizeof what, "meshes[%zu].primitives", ms->mesh);
  return json_objects(j, depth + 1, what, prim_begin, prim_member, ms);
}

static gf_status top_member(json *j, const char *key, size_t klen, int esc, void *user,
                            int depth) {
  reader *r = j->r;
  scan_state *ss = user;
  if (esc)
    return json_fail(j, "an escaped key in the top-level object");
  if (key_is(key, klen, "images")) {
    if (r->images_key_at)
      return json_fail(j, "two \"images\" members");
    r->images_key_at = (size_t)(key - j->s) - 1;
    if (j->at < j->n && j->s[j->at] == '[') { /* count the elements */
      size_t save = j->at;
      j->at++;
      json_ws(j);
      if (j->at < j->n && j->s[j->at] != ']')
        for (;;) {
          gf_status st = json_value(j, depth + 1);
          if (st)
            return st;
          r->image_count++;
          json_ws(j);
          if (j->at < j->n && j->s[j->at] == ',') {
            j->at++;
            continue;
          }
          break;
        }
      j->at = save;
    }
    return json_value(j, depth + 1);
  }
  if (key_is(key, klen, "meshes")) {
    if (ss->seen_meshes)
      return json_fail(j, "two \"meshes\" members");
    ss->seen_meshes = 1;
    mesh_scan ms = {0, 0, 0};
    return json_objects(j, depth + 1, "meshes", mesh_begin, mesh_member, &ms);
  }
  if (!key_is(key, klen, "buffers"))
    return json_value(j, depth + 1);
  if (ss->seen_buffers)
    return json_fail(j, "two \"buffers\" members");
  ss->seen_buffers = 1;
  if (j->at >= j->n || j->s[j->at] != '[')
    return fail(r, GF_ERR_FORMAT, "buffers: not an array");
  /* Count first (a bound for the allocation), then scan each. */
  size_t start = j->at;
  j->at++;
  json_ws(j);
  size_t count = 0;
  if (j->at < j->n && j->s[j->at] != ']')
    for (;;) {
      gf_status st = json_value(j, depth + 1);
      if (st)
        return st;
      count++;
      json_ws(j);
      if (j->at < j->n && j->s[j->at] == ',') {
        j->at++;
        continue;
      }
      break;
    }
  if (j->at >= j->n || j->s[j->at] != ']')
    return json_fail(j, "',' or ']' expected");
  size_t end = j->at + 1;
  r->buffers = calloc(count ? count : 1, sizeof *r->buffers);
  if (!r->buffers)
    return nomem(r);
  r->buffer_count = count;
  j->at = start + 1;
  for (size_t i = 0; i < count; i++) {
    json_ws(j);
    if (j->s[j->at] != '{')
      return fail(r, GF_ERR_FORMAT, "buffers[%zu]: not an object", i);
    r->buffers[i].object_at = j->at + 1;
    gf_status st = json_object(j, depth + 2, buffer_member, &i);
    if (st)
      return st;
    if (!r->buffers[i].length_end)
      return fail(r, GF_ERR_FORMAT, "buffers[%zu]: no byteLength", i);
    json_ws(j);
    j->at++; /* ',' or ']' */
  }
  j->at = end;
  return GF_OK;
}

/* Scans the whole JSON and writes the text tinygltf parses. */
static gf_status json_buffers(reader *r, const char *s, size_t n, char **out, size_t *out_size) {
  json j = {r, s, n, 0};
  if (n >= 3 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB &&
      (unsigned char)s[2] == 0xBF)
    j.at = 3;
  size_t body = j.at;
  json_ws(&j);
  if (j.at >= n || s[j.at] != '{')
    return json_fail(&j, "the JSON is not an object");
  scan_state ss = {0, 0, 0};
  gf_status st = json_object(&j, 0, top_member, &ss);
  if (st)
    return st;
  json_ws(&j);
  if (j.at != n)
    return json_fail(&j, "text after the JSON object");
  /* Each primitive's "indices" key becomes "_ndices" (same length). */
  char *renamed = malloc(n + 1);
  if (!renamed)
    return nomem(r);
  memcpy(renamed, s, n);
  for (size_t i = 0; i < r->prim_count; i++)
    if (r->prims[i].key_at)
      renamed[r->prims[i].key_at + 1] = '_';
  if (r->images_key_at)
    renamed[r->images_key_at + 1] = '_';
  s = renamed;
  /* Each buffer: uri value replaced (or a uri inserted), byteLength -> 1. */
  size_t extra = 64 * r->buffer_count + 1;
  char *o = malloc(n - body + extra);
  if (!o) {
    free(renamed);
    return nomem(r);
  }
  size_t w = 0, at = body;
  for (size_t i = 0; i < r->buffer_count; i++) {
    buffer *b = &r->buffers[i];
    char tag[48];
    snprintf(tag, sizeof tag, "\"gf-buffer-%zu\"", i);
    /* edits in file order: the insertion, the uri and the length */
    size_t cuts[2][2] = {{b->uri_at, b->uri_end}, {b->length_at, b->length_end}};
    const char *with[2] = {tag, "1"};
    int order[2] = {0, 1};
    if (!b->has_uri || cuts[1][0] < cuts[0][0]) {
      order[0] = 1;
      order[1] = 0;
    }
    if (!b->has_uri) {
      memcpy(o + w, s + at, b->object_at - at);
      w += b->object_at - at;
      at = b->object_at;
      w += (size_t)sprintf(o + w, "\"uri\":%s,", tag);
    }
    for (int k = 0; k < 2; k++) {
      int e = order[k];
      if (e == 0 && !b->has_uri)
        continue;
      memcpy(o + w, s + at, cuts[e][0] - at);
      w += cuts[e][0] - at;
      size_t l = strlen(with[e]);
      memcpy(o + w, with[e], l);
      w += l;
      at = cuts[e][1];
    }
  }
  memcpy(o + w, s + at, n - at);
  w += n - at;
  o[w] = 0;
  free(renamed);
  *out = o;
  *out_size = w;
  return GF_OK;
}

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

static gf_status load_data_uri(reader *r, size_t i, buffer *b) {
  const char *u = b->uri, *comma = strchr(u, ',');
  if (!comma || comma - u < 12 || memcmp(comma - 7, ";base64", 7) != 0)
    return fail(r, GF_ERR_UNSUPPORTED, "buffers[%zu].uri: a data: URI that is not base64", i);
  const char *p = comma + 1;
  size_t n = strlen(p);
  while (n && p[n - 1] == '=')
    n--;
  size_t bytes = n / 4 * 3 + (n % 4 ? n % 4 - 1 : 0);
  if (n % 4 == 1)
    return fail(r, GF_ERR_FORMAT, "buffers[%zu].uri: truncated base64", i);
  if (bytes < b->byte_length)
    return fail(r, GF_ERR_FORMAT, "buffers[%zu]: the data: URI holds %zu bytes, byteLength says %zu",
                i, bytes, b->byte_length);
  unsigned char *d = malloc(bytes ? bytes : 1);
  if (!d)
    return nomem(r);
  size_t w = 0;
  uint32_t acc = 0;
  int bits = 0;
  for (size_t k = 0; k < n; k++) {
    int v = b64((unsigned char)p[k]);
    if (v < 0) {
      free(d);
      return fail(r, GF_ERR_FORMAT, "buffers[%zu].uri: character %zu is not base64", i,
                  (size_t)(p + k - u));
    }
    acc = acc << 6 | (uint32_t)v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      d[w++] = (unsigned char)(acc >> bits);
    }
  }
  b->owned = d;
  b->data = d;
  return GF_OK;
}

/* The URI rules: a relative path of '/'-separated segments, percent-decoded,
 * that stays inside the folder; no scheme, no query, no backslash. */
static gf_status resolve_uri(reader *r, size_t i, const char *what, const char *uri,
                             char **path) {
  size_t n = strlen(uri);
  if (n == 0)
    return fail(r, GF_ERR_FORMAT, "%s[%zu].uri: empty", what, i);
  if (uri[0] == '/')
    return fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s' is an absolute path (only files "
                "inside the glTF's folder are read)", what, i, uri);
  for (size_t k = 0; k < n; k++) {
    unsigned char c = (unsigned char)uri[k];
    if (c == ':')
      return fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s' has a URI scheme (only data: "
                  "URIs and relative paths are read)", what, i, uri);
    if (c == '\\' || c == '?' || c == '#' || c < 0x20)
      return fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s' is not a plain relative path",
                  what, i, uri);
  }
  char *dec = malloc(n + 1);
  if (!dec)
    return nomem(r);
  size_t w = 0;
  for (size_t k = 0; k < n; k++) {
    if (uri[k] != '%') {
      dec[w++] = uri[k];
      continue;
    }
    int h1 = k + 2 < n ? hexval((unsigned char)uri[k + 1]) : -1;
    int h2 = h1 >= 0 ? hexval((unsigned char)uri[k + 2]) : -1;
    if (h1 < 0 || h2 < 0 || (h1 == 0 && h2 == 0) || (h1 == 2 && h2 == 15) ||
        (h1 == 5 && h2 == 12)) {
      free(dec);
      return fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s': an invalid or refused %%-escape",
                  what, i, uri);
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
        return fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s' leaves the glTF's folder", what,
                    i, uri);
      }
    } else if (l && !(l == 1 && s[0] == '.')) {
      depth++;
    }
    s += l + (e ? 1 : 0);
  }
  if (!r->dir) {
    free(dec);
    return fail(r, GF_ERR_UNSUPPORTED, "%s[%zu].uri: '%.100s': external files are read only "
                "when the glTF is read from a file", what, i, uri);
  }
  size_t dl = strlen(r->dir);
  char *full = malloc(dl + w + 2);
  if (!full) {
    free(dec);
    return nomem(r);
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
    gf_status st = fail(r, GF_ERR_IO, "%s[%zu].uri: cannot open '%s': %s", what, i, full,
                        strerror(e));
    free(full);
    return st;
  }
  size_t rl = strlen(real_dir);
  int inside = strncmp(real, real_dir, rl) == 0 && (real[rl] == '/' || rl == 1);
  free(real_dir);
  free(real);
  if (!inside) {
    gf_status st = fail(r, GF_ERR_UNSUPPORTED,
                        "%s[%zu].uri: '%.100s' leads out of the glTF's folder", what, i, uri);
    free(full);
    return st;
  }
  *path = full;
  return GF_OK;
}

static gf_status load_buffers(reader *r) {
  size_t external = 0;
  for (size_t i = 0; i < r->buffer_count; i++) {
    buffer *b = &r->buffers[i];
    if (!b->has_uri) {
      if (i == 0 && r->is_glb && r->bin) {
        if (b->byte_length > r->bin_size)
          return fail(r, GF_ERR_FORMAT, "buffers[0]: byteLength %zu exceeds the BIN chunk's %zu "
                      "bytes", b->byte_length, r->bin_size);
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
    char *path = NULL;
    gf_status st = resolve_uri(r, i, "buffers", b->uri, &path);
    if (st)
      return st;
    if (external >= r->max_bytes) {
      free(path);
      return fail(r, GF_ERR_LIMIT, "buffers[%zu]: the buffers exceed the limit of %zu bytes", i,
                  r->max_bytes);
    }
    void *data = NULL;
    size_t size = 0;
    gf_error e2;
    st = gf_read_file(path, r->max_bytes - external, &data, &size, &e2);
    free(path);
    if (st)
      return fail(r, st, "buffers[%zu]: %s", i, e2.message);
    external += size;
    b->owned = data;
    if (size < b->byte_length)
      return fail(r, GF_ERR_FORMAT, "buffers[%zu]: '%.100s' holds %zu bytes, byteLength says %zu",
                  i, b->uri, size, b->byte_length);
    b->data = data;
  }
  return GF_OK;
}

/* ---- 4. Buffer views -------------------------------------------------- */

static gf_status check_views(reader *r) {
  gf_gltf_doc *d = r->doc;
  for (size_t i = 0; i < d->view_count; i++) {
    const gf_gltf_view *v = &d->views[i];
    if (v->buffer < 0 || (size_t)v->buffer >= r->buffer_count)
      return fail(r, GF_ERR_FORMAT, "bufferViews[%zu].buffer: %lld names no buffer (%zu)", i,
                  v->buffer, r->buffer_count);
    const buffer *b = &r->buffers[v->buffer];
    if (v->byte_length == 0 || v->byte_offset > b->byte_length ||
        v->byte_length > b->byte_length - v->byte_offset)
      return fail(r, GF_ERR_FORMAT,
                  "bufferViews[%zu]: bytes %zu to %zu lie outside buffers[%lld] (%zu bytes)", i,
                  v->byte_offset, v->byte_offset + v->byte_length, v->buffer, b->byte_length);
    if (v->byte_stride && (v->byte_stride < 4 || v->byte_stride > 252 || v->byte_stride % 4))
      return fail(r, GF_ERR_FORMAT, "bufferViews[%zu].byteStride: %zu (must be 4 to 252, a "
                  "multiple of 4)", i, v->byte_stride);
    if (!v->has_meshopt)
      continue;
    const gf_gltf_meshopt *m = &v->meshopt;
    if (m->buffer < 0 || (size_t)m->buffer >= r->buffer_count || !r->buffers[m->buffer].data)
      return fail(r, GF_ERR_FORMAT, "bufferViews[%zu].extensions.EXT_meshopt_compression.buffer: "
                  "%lld names no buffer with data", i, m->buffer);
    const buffer *mb = &r->buffers[m->buffer];
    if (m->byte_length == 0 || m->byte_offset > mb->byte_length ||
        m->byte_length > mb->byte_length - m->byte_offset)
      return fail(r, GF_ERR_FORMAT, "bufferViews[%zu].extensions.EXT_meshopt_compression: bytes "
                  "%zu to %zu lie outside buffers[%lld] (%zu bytes)", i, m->byte_offset,
                  m->byte_offset + m->byte_length, m->buffer, mb->byte_length);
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
      return fail(r, GF_ERR_FORMAT, "bufferViews[%zu].extensions.EXT_meshopt_compression: an "
                  "invalid mode, filter, count or byteStride", i);
    if ((uint64_t)m->count * m->byte_stride > v->byte_length)
      return fail(r, GF_ERR_FORMAT, "bufferViews[%zu].extensions.EXT_meshopt_compression: %zu "
                  "elements of %zu bytes exceed the view's %zu bytes", i, m->count,
                  m->byte_stride, v->byte_length);
  }
  return GF_OK;
}

/* The bytes of view i (decoding EXT_meshopt_compression on first use). */
static gf_status view_bytes(reader *r, long long i, const char *user, const unsigned char **out,
                            size_t *len) {
  gf_gltf_doc *d = r->doc;
  if (i < 0 || (size_t)i >= d->view_count)
    return fail(r, GF_ERR_FORMAT, "%s: bufferView %lld does not exist (%zu)", user, i,
                d->view_count);
  const gf_gltf_view *v = &d->views[i];
  *len = v->byte_length;
  if (!v->has_meshopt) {
    const buffer *b = &r->buffers[v->buffer];
    if (!b->data)
      return fail(r, GF_ERR_FORMAT, "%s: bufferViews[%lld] lies in buffers[%lld], which has no "
                  "data (no uri, and not the GLB BIN chunk)", user, i, v->buffer);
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
      return fail(r, GF_ERR_LIMIT, "bufferViews[%lld]: %zu decompressed bytes exceed the limit "
                  "(64 times the input)", i, bytes);
    unsigned char *dst = calloc(v->byte_length, 1);
    if (!dst)
      return nomem(r);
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
      return fail(r, GF_ERR_FORMAT, "bufferViews[%lld]: the meshopt %s stream is corrupt (code "
                  "%d)", i, m->mode == 0 ? "vertex" : "index", rc);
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

/* ---- 5. Accessors ----------------------------------------------------- */

static int comp_size(int t) {
  switch (t) {
  case 5120: case 5121: return 1;
  case 5122: case 5123: return 2;
  case 5125: case 5126: return 4;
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
  gf_status st = view_bytes(r, view, path, &bytes, &len);
  if (st)
    return st;
  const gf_gltf_view *v = &r->doc->views[view];
  if (stride == 0)
    stride = elem;
  if (stride < elem)
    return fail(r, GF_ERR_FORMAT, "%s: elements of %zu bytes overlap at byteStride %zu", path,
                elem, stride);
  if (offset % (size_t)csize || (v->byte_offset + offset) % (size_t)csize)
    return fail(r, GF_ERR_FORMAT, "%s: byteOffset %zu is not aligned to its %d-byte components",
                path, offset, csize);
  uint64_t need = (uint64_t)offset + (uint64_t)stride * (count - 1) + elem;
  if (offset > len || need > len)
    return fail(r, GF_ERR_FORMAT, "%s: %zu elements from byte %zu at stride %zu need %llu bytes; "
                "bufferViews[%lld] has %zu", path, count, offset, stride,
                (unsigned long long)need, view, len);
  *base = bytes + offset;
  return GF_OK;
}

/* Reads accessor k as count * components doubles (malloc'd). */
static gf_status read_accessor(reader *r, long long k, size_t limit, double **out, size_t *count,
                               int *components) {
  gf_gltf_doc *d = r->doc;
  char path[64];
  snprintf(path, sizeof path, "accessors[%lld]", k);
  if (k < 0 || (size_t)k >= d->accessor_count)
    return fail(r, GF_ERR_FORMAT, "%s does not exist (%zu accessors)", path, d->accessor_count);
  const gf_gltf_accessor *a = &d->accessors[k];
  int cs = comp_size(a->component_type);
  if (!cs)
    return fail(r, GF_ERR_FORMAT, "%s.componentType: %d is not one glTF allows", path,
                a->component_type);
  if (a->components < 1 || a->components > 4)
    return fail(r, GF_ERR_UNSUPPORTED, "%s.type: not SCALAR or VEC2..VEC4", path);
  if (a->normalized && a->component_type == 5126)
    return fail(r, GF_ERR_FORMAT, "%s: a normalized FLOAT accessor", path);
  if (a->count < 1 || a->count > limit)
    return fail(r, a->count ? GF_ERR_LIMIT : GF_ERR_FORMAT, "%s.count: %zu (must be 1 to %zu)",
                path, a->count, limit);
  size_t nc = (size_t)a->components, elem = nc * (size_t)cs;
  /* Without a bufferView the data is zeros: a tiny file must not make a huge
   * array (the same bound as for decompression). */
  if (a->view < 0 && a->count > (r->input_size * 64 + ((size_t)16 << 20)) / elem)
    return fail(r, GF_ERR_LIMIT, "%s.count: %zu elements without a bufferView exceed the limit "
                "for a file of %zu bytes", path, a->count, r->input_size);
  double *v = calloc(a->count * nc, sizeof *v);
  if (!v)
    return nomem(r);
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
          v[e * nc + c] = comp_get(base + e * stride + c * (size_t)cs, a->component_type,
                                   a->normalized);
    }
  } else if (a->byte_offset) {
    st = fail(r, GF_ERR_FORMAT, "%s: byteOffset without a bufferView", path);
  }
  if (!st && a->sparse_count) {
    char sp[96];
    if (a->sparse_count < 1 || (size_t)a->sparse_count > a->count) {
      st = fail(r, GF_ERR_FORMAT, "%s.sparse.count: %lld (must be 1 to %zu)", path,
                a->sparse_count, a->count);
      goto done;
    }
    size_t n = (size_t)a->sparse_count;
    int it = a->sparse_indices_type, is = comp_size(it);
    if (it != 5121 && it != 5123 && it != 5125) {
      st = fail(r, GF_ERR_FORMAT, "%s.sparse.indices.componentType: %d", path, it);
      goto done;
    }
    if (a->sparse_indices_offset < 0 || a->sparse_values_offset < 0) {
      st = fail(r, GF_ERR_FORMAT, "%s.sparse: a negative byteOffset", path);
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
        st = fail(r, GF_ERR_FORMAT, "%s.sparse.indices: element %zu is %.0f (must increase and "
                  "be below %zu)", path, e, idx, a->count);
        goto done;
      }
      prev = idx;
      for (size_t c = 0; c < nc; c++)
        v[(size_t)idx * nc + c] = comp_get(vb + e * elem + c * (size_t)cs, a->component_type,
                                           a->normalized);
    }
  }
  if (!st)
    for (size_t e = 0; e < a->count * nc; e++)
      if (!isfinite(v[e])) {
        st = fail(r, GF_ERR_FORMAT, "%s: element %zu component %zu is not finite", path, e / nc,
                  e % nc);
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

/* ---- 6. Primitives into the mesh -------------------------------------- */

static void mat_mul(const double a[16], const double b[16], double out[16]) {
  double t[16];
  for (int c = 0; c < 4; c++)
    for (int rr = 0; rr < 4; rr++) {
      double s = 0;
      for (int k = 0; k < 4; k++)
        s += a[k * 4 + rr] * b[c * 4 + k];
      t[c * 4 + rr] = s;
    }
  memcpy(out, t, sizeof t);
}

static void node_matrix(const gf_gltf_node *n, double m[16]) {
  if (n->has_matrix) {
    memcpy(m, n->matrix, 16 * sizeof(double));
    return;
  }
  double x = n->rotation[0], y = n->rotation[1], z = n->rotation[2], w = n->rotation[3];
  double q = sqrt(x * x + y * y + z * z + w * w);
  if (q > 0) {
    x /= q;
    y /= q;
    z /= q;
    w /= q;
  }
  double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                 2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                 2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; c++) {
    for (int rr = 0; rr < 3; rr++)
      m[c * 4 + rr] = R[c * 3 + rr] * n->scale[c];
    m[c * 4 + 3] = 0;
  }
  for (int rr = 0; rr < 3; rr++)
    m[12 + rr] = n->translation[rr];
  m[15] = 1;
}

static int grow(void **p, size_t *cap, size_t need, size_t elem) {
  if (need <= *cap)
    return 1;
  size_t c = *cap ? *cap : 256;
  while (c < need)
    c *= 2;
  void *q = realloc(*p, c * elem);
  if (!q)
    return 0;
  *p = q;
  *cap = c;
  return 1;
}

/* Grows positions and every kept attribute together to one capacity. */
static int grow_vertices(reader *r, size_t need) {
  if (need <= r->cap_v)
    return 1;
  size_t c = r->cap_v ? r->cap_v : 256;
  while (c < need)
    c *= 2;
  double *p = realloc(r->pos, c * 3 * sizeof(double));
  if (!p)
    return 0;
  r->pos = p;
  if (r->want_uv) {
    double *q = realloc(r->uv, c * 2 * sizeof(double));
    if (!q)
      return 0;
    r->uv = q;
  }
  if (r->want_nrm) {
    float *q = realloc(r->nrm, c * 3 * sizeof(float));
    if (!q)
      return 0;
    r->nrm = q;
  }
  if (r->want_col) {
    float *q = realloc(r->col, c * 3 * sizeof(float));
    if (!q)
      return 0;
    r->col = q;
  }
  r->cap_v = c;
  return 1;
}

static uint64_t hash_pos(const double *p) {
  uint64_t h = 1469598103934665603ull, u;
  for (int k = 0; k < 3; k++) {
    memcpy(&u, &p[k], 8);
    h = (h ^ u) * 1099511628211ull;
    h ^= h >> 29;
  }
  return h;
}

typedef struct prim_data {
  double *pos, *nrm, *uv, *col;
  size_t n;
  int col_comp;
  double *idx;
  size_t idx_count;
} prim_data;

static void prim_free(prim_data *p) {
  free(p->pos);
  free(p->nrm);
  free(p->uv);
  free(p->col);
  free(p->idx);
}

static gf_status attribute(reader *r, const char *where, const char *what, long long k,
                           int want, int want2, prim_data *p, double **out, int *comps) {
  size_t n;
  int c;
  gf_status st = read_accessor(r, k, r->max_elements, out, &n, &c);
  if (st)
    return st;
  if (c != want && c != want2)
    return fail(r, GF_ERR_FORMAT, "%s.attributes.%s: accessors[%lld] has %d components, not %d",
                where, what, k, c, want);
  if (p->n && n != p->n)
    return fail(r, GF_ERR_FORMAT, "%s.attributes.%s: accessors[%lld] has %zu elements, POSITION "
                "%zu", where, what, k, n, p->n);
  p->n = n;
  if (comps)
    *comps = c;
  return GF_OK;
}

static gf_status draco_data(reader *r, const char *where, const gf_gltf_primitive *pr,
                            prim_data *p) {
  const unsigned char *bytes = NULL;
  size_t len = 0;
  char path[128];
  snprintf(path, sizeof path, "%s.extensions.KHR_draco_mesh_compression", where);
  gf_status st = view_bytes(r, pr->draco_view, path, &bytes, &len);
  if (st)
    return st;
  if (pr->draco_position < 0)
    return fail(r, GF_ERR_FORMAT, "%s.attributes: no POSITION", path);
  long long ids[4] = {pr->draco_position, pr->normal >= 0 ? pr->draco_normal : -1,
                      pr->texcoord >= 0 ? pr->draco_texcoord : -1,
                      pr->color >= 0 ? pr->draco_color : -1};
  gf_gltf_draco dd;
  st = gf__gltf_draco_decode(bytes, len, r->name, path, ids, r->max_elements, &dd, r->err);
  if (st)
    return st;
  p->n = dd.point_count;
  p->idx_count = 3 * dd.face_count;
  float *src[4] = {dd.position, dd.normal, dd.texcoord, dd.color};
  double **dst[4] = {&p->pos, &p->nrm, &p->uv, &p->col};
  int comps[4] = {3, 3, 2, 4};
  for (int a = 0; a < 4 && !st; a++) {
    if (!src[a])
      continue;
    size_t m = p->n * (size_t)comps[a];
    *dst[a] = malloc((m ? m : 1) * sizeof(double));
    if (!*dst[a]) {
      st = nomem(r);
      break;
    }
    for (size_t i = 0; i < m; i++) {
      (*dst[a])[i] = src[a][i];
      if (!isfinite(src[a][i]))
        st = fail(r, GF_ERR_FORMAT, "%s: a decoded value is not finite", path);
    }
  }
  p->col_comp = 4;
  if (!st) {
    p->idx = malloc((p->idx_count ? p->idx_count : 1) * sizeof(double));
    if (!p->idx)
      st = nomem(r);
    for (size_t i = 0; !st && i < p->idx_count; i++)
      p->idx[i] = dd.faces[i];
  }
  /* The accessors describe the decoded data: their counts must agree. */
  if (!st && pr->position >= 0 && (size_t)pr->position < r->doc->accessor_count &&
      r->doc->accessors[pr->position].count != p->n)
    st = fail(r, GF_ERR_FORMAT, "%s: %zu decoded points, accessors[%lld].count says %zu", path,
              p->n, pr->position, r->doc->accessors[pr->position].count);
  gf__gltf_draco_free(&dd);
  return st;
}

/* Adds primitive `pi` of a mesh instance with world matrix m. */
static gf_status add_primitive(reader *r, size_t pi, const char *where, const double m[16],
                               size_t first_vertex) {
  const gf_gltf_primitive *pr = &r->doc->primitives[pi];
  if (pr->mode >= 0 && pr->mode <= 3) {
    static const char *const names[] = {"points", "lines", "line loops", "line strips"};
    return fail(r, GF_ERR_UNSUPPORTED, "%s.mode: %d (%s): only triangles, strips and fans are "
                "read", where, pr->mode, names[pr->mode]);
  }
  if (pr->mode < 4 || pr->mode > 6)
    return fail(r, GF_ERR_FORMAT, "%s.mode: %d is not a glTF mode", where, pr->mode);
  if (pr->position < 0)
    return fail(r, GF_ERR_FORMAT, "%s.attributes: no POSITION", where);
  prim_data p = {0};
  gf_status st;
  if (pr->has_draco) {
    st = draco_data(r, where, pr, &p);
  } else {
    st = attribute(r, where, "POSITION", pr->position, 3, 3, &p, &p.pos, NULL);
    if (!st && pr->normal >= 0)
      st = attribute(r, where, "NORMAL", pr->normal, 3, 3, &p, &p.nrm, NULL);
    if (!st && pr->texcoord >= 0)
      st = attribute(r, where, "TEXCOORD_0", pr->texcoord, 2, 2, &p, &p.uv, NULL);
    if (!st && pr->color >= 0)
      st = attribute(r, where, "COLOR_0", pr->color, 3, 4, &p, &p.col, &p.col_comp);
    if (!st && pr->indices >= 0) {
      int c;
      st = read_accessor(r, pr->indices, 3 * r->max_elements, &p.idx, &p.idx_count, &c);
      if (!st) {
        int t = r->doc->accessors[pr->indices].component_type;
        if (c != 1 || (t != 5121 && t != 5123 && t != 5125) ||
            r->doc->accessors[pr->indices].normalized)
          st = fail(r, GF_ERR_FORMAT, "%s.indices: accessors[%lld] is not unsigned integer "
                    "SCALAR", where, pr->indices);
      }
    }
  }
  if (st) {
    prim_free(&p);
    return st;
  }
  /* Corner list, then triangles. */
  size_t corners = p.idx ? p.idx_count : p.n;
  if (p.idx)
    for (size_t i = 0; i < p.idx_count; i++)
      if (p.idx[i] >= (double)p.n) {
        st = fail(r, GF_ERR_FORMAT, "%s.indices: element %zu is %.0f, past the %zu vertices",
                  where, i, p.idx[i], p.n);
        prim_free(&p);
        return st;
      }
  size_t tris = pr->mode == 4 ? corners / 3 : corners >= 3 ? corners - 2 : 0;
  if (pr->mode == 4 && corners % 3) {
    prim_free(&p);
    return fail(r, GF_ERR_FORMAT, "%s: %zu %s is not a multiple of 3", where, corners,
                p.idx ? "indices" : "vertices");
  }
  if (r->nv + p.n > r->max_elements || r->nf + tris > r->max_elements) {
    prim_free(&p);
    return fail(r, GF_ERR_LIMIT, "%s: more than %zu vertices or faces", where, r->max_elements);
  }
  /* Instancing multiplies: the flattened scene is bounded by the file size
   * (--mesh reads one mesh). */
  size_t bound = r->input_size * 64 + ((size_t)1 << 20);
  if (r->nv + p.n + r->nf + tris > bound) {
    prim_free(&p);
    return fail(r, GF_ERR_LIMIT, "%s: the flattened scene exceeds %zu vertices and faces (64 per "
                "byte of the file); pick one mesh", where, bound);
  }
  /* Normal matrix: the cofactors of the upper 3x3 (det * inverse transpose). */
  double a[9] = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]}; /* columns */
  double cof[9];
  for (int c = 0; c < 3; c++)
    for (int rr = 0; rr < 3; rr++) {
      int c1 = (c + 1) % 3, c2 = (c + 2) % 3, r1 = (rr + 1) % 3, r2 = (rr + 2) % 3;
      cof[c * 3 + rr] = a[c1 * 3 + r1] * a[c2 * 3 + r2] - a[c1 * 3 + r2] * a[c2 * 3 + r1];
    }
  double det = a[0] * cof[0] + a[1] * cof[1] + a[2] * cof[2];
  /* uv: the base-colour texture's KHR_texture_transform when it uses set 0. */
  double tu[6] = {1, 0, 0, 1, 0, 0}; /* u' = tu0 u + tu2 v + tu4; v' = tu1 u + tu3 v + tu5 */
  if (pr->material >= 0 && (size_t)pr->material < r->doc->material_count) {
    const gf_gltf_material *mt = &r->doc->materials[pr->material];
    if (mt->has_transform && mt->base_texcoord == 0) {
      double cs = cos(mt->rotation), sn = sin(mt->rotation);
      tu[0] = cs * mt->scale[0];
      tu[1] = -sn * mt->scale[0];
      tu[2] = sn * mt->scale[1];
      tu[3] = cs * mt->scale[1];
      tu[4] = mt->offset[0];
      tu[5] = mt->offset[1];
    }
  }
  uint32_t *map = malloc((p.n ? p.n : 1) * sizeof *map);
  if (!map || !grow_vertices(r, r->nv + p.n) ||
      !grow((void **)&r->faces, &r->cap_f, r->nf + tris, 3 * sizeof(uint32_t))) {
    free(map);
    prim_free(&p);
    return nomem(r);
  }
  /* Hash of this instance's vertices (first_vertex on), rebuilt as it grows. */
  size_t want_cap = 1;
  while (want_cap < 2 * (r->nv + p.n - first_vertex) + 16)
    want_cap *= 2;
  if (want_cap > r->hash_cap || r->hash_first != first_vertex) {
    if (want_cap > r->hash_cap) {
      uint32_t *h = malloc(want_cap * sizeof *h);
      if (!h) {
        free(map);
        prim_free(&p);
        return nomem(r);
      }
      free(r->hash);
      r->hash = h;
      r->hash_cap = want_cap;
    }
    uint32_t *h = r->hash;
    want_cap = r->hash_cap;
    r->hash_first = first_vertex;
    memset(h, 0xff, want_cap * sizeof *h);
    for (size_t v = first_vertex; v < r->nv; v++) {
      size_t s = hash_pos(r->pos + 3 * v) & (want_cap - 1);
      while (h[s] != UINT32_MAX)
        s = (s + 1) & (want_cap - 1);
      h[s] = (uint32_t)v;
    }
  }
  for (size_t v = 0; v < p.n; v++) {
    const double *q = p.pos + 3 * v;
    double w[3];
    for (int rr = 0; rr < 3; rr++)
      w[rr] = m[rr] * q[0] + m[4 + rr] * q[1] + m[8 + rr] * q[2] + m[12 + rr];
    if (!isfinite(w[0]) || !isfinite(w[1]) || !isfinite(w[2])) {
      free(map);
      prim_free(&p);
      return fail(r, GF_ERR_FORMAT, "%s: vertex %zu is not finite after its node transform",
                  where, v);
    }
    for (int rr = 0; rr < 3; rr++)
      w[rr] += 0.0; /* -0 becomes +0 */
    size_t s = hash_pos(w) & (r->hash_cap - 1);
    uint32_t found = UINT32_MAX;
    while (!r->keep_vertices && r->hash[s] != UINT32_MAX) {
      if (memcmp(r->pos + 3 * (size_t)r->hash[s], w, sizeof w) == 0) {
        found = r->hash[s];
        break;
      }
      s = (s + 1) & (r->hash_cap - 1);
    }
    double uvv[2] = {0, 0};
    if (p.uv) {
      double u0 = p.uv[2 * v], v0 = p.uv[2 * v + 1];
      uvv[0] = tu[0] * u0 + tu[2] * v0 + tu[4];
      uvv[1] = tu[1] * u0 + tu[3] * v0 + tu[5]; /* v down, as gf's own (formats/mesh.md) */
    }
    if (found != UINT32_MAX) {
      map[v] = found;
      if (r->uv && p.uv && (r->uv[2 * found] != uvv[0] || r->uv[2 * found + 1] != uvv[1]))
        r->uv_conflicts++;
      continue;
    }
    size_t id = r->nv++;
    if (!r->keep_vertices)
      r->hash[s] = (uint32_t)id;
    map[v] = (uint32_t)id;
    memcpy(r->pos + 3 * id, w, sizeof w);
    if (r->uv) {
      r->uv[2 * id] = uvv[0];
      r->uv[2 * id + 1] = uvv[1];
    }
    if (r->nrm) {
      float *o = r->nrm + 3 * id;
      o[0] = o[1] = o[2] = 0;
      if (p.nrm) {
        const double *nn = p.nrm + 3 * v;
        double t[3], len = 0;
        for (int rr = 0; rr < 3; rr++) {
          t[rr] = cof[rr] * nn[0] + cof[3 + rr] * nn[1] + cof[6 + rr] * nn[2];
          len += t[rr] * t[rr];
        }
        len = sqrt(len) * (det < 0 ? -1 : 1);
        if (len != 0 && isfinite(len))
          for (int rr = 0; rr < 3; rr++)
            o[rr] = (float)(t[rr] / len);
      }
    }
    if (r->col) {
      float *o = r->col + 3 * id;
      for (int rr = 0; rr < 3; rr++)
        o[rr] = p.col ? (float)p.col[(size_t)p.col_comp * v + (size_t)rr] : 1.0f;
    }
  }
  /* Triangles; negative determinants mirror, so the winding flips back. */
  int flip = det < 0;
  for (size_t t = 0; t < tris; t++) {
    size_t c[3];
    if (pr->mode == 4) {
      c[0] = 3 * t, c[1] = 3 * t + 1, c[2] = 3 * t + 2;
    } else if (pr->mode == 5) {
      c[0] = t, c[1] = t + 1 + t % 2, c[2] = t + 2 - t % 2;
    } else {
      c[0] = t + 1, c[1] = t + 2, c[2] = 0;
    }
    uint32_t f[3];
    for (int k = 0; k < 3; k++) {
      size_t src = p.idx ? (size_t)p.idx[c[k]] : c[k];
      f[k] = map[src];
    }
    /* Strips and fans repeat a vertex to restart: those are not faces. */
    if (pr->mode != 4 && (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]))
      continue;
    if (flip) {
      uint32_t tmp = f[1];
      f[1] = f[2];
      f[2] = tmp;
    }
    memcpy(r->faces + 3 * r->nf, f, sizeof f);
    r->nf++;
  }
  free(map);
  prim_free(&p);
  return GF_OK;
}

static gf_status add_mesh(reader *r, long long mi, const double m[16]) {
  gf_gltf_doc *d = r->doc;
  if (mi < 0 || (size_t)mi >= d->mesh_count)
    return fail(r, GF_ERR_FORMAT, "meshes[%lld] does not exist (%zu meshes)", mi, d->mesh_count);
  const gf_gltf_mesh *me = &d->meshes[mi];
  size_t first = r->nv;
  for (size_t k = 0; k < me->primitive_count; k++) {
    char where[64];
    snprintf(where, sizeof where, "meshes[%lld].primitives[%zu]", mi, k);
    gf_status st = add_primitive(r, me->first_primitive + k, where, m, first);
    if (st)
      return st;
  }
  return GF_OK;
}

/* Which attributes every primitive to be read has (only those are kept). */
static void attributes_of(reader *r, long long mi, int *any, int *uv, int *nrm, int *col) {
  const gf_gltf_mesh *me = &r->doc->meshes[mi];
  for (size_t k = 0; k < me->primitive_count; k++) {
    const gf_gltf_primitive *p = &r->doc->primitives[me->first_primitive + k];
    int first = !*any;
    *any = 1;
    int hu = p->texcoord >= 0, hn = p->normal >= 0, hc = p->color >= 0;
    *uv = first ? hu : *uv && hu;
    *nrm = first ? hn : *nrm && hn;
    *col = first ? hc : *col && hc;
  }
}

/* Instances of the default scene, depth first, as (mesh, world matrix). */
typedef struct instance {
  long long mesh;
  double m[16];
} instance;

static gf_status collect(reader *r, instance **out, size_t *count) {
  gf_gltf_doc *d = r->doc;
  *out = NULL;
  *count = 0;
  static const double I[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (d->node_count == 0 && d->scene_count == 0) { /* meshes only: each once */
    instance *in = calloc(d->mesh_count ? d->mesh_count : 1, sizeof *in);
    if (!in)
      return nomem(r);
    for (size_t i = 0; i < d->mesh_count; i++) {
      in[i].mesh = (long long)i;
      memcpy(in[i].m, I, sizeof I);
    }
    *out = in;
    *count = d->mesh_count;
    return GF_OK;
  }
  unsigned char *seen = calloc(d->node_count ? d->node_count : 1, 1), *child = NULL;
  long long *roots = NULL;
  size_t root_count = 0;
  if (!seen)
    return nomem(r);
  long long scene = d->default_scene >= 0 ? d->default_scene : d->scene_count ? 0 : -1;
  if (scene >= (long long)d->scene_count) {
    free(seen);
    return fail(r, GF_ERR_FORMAT, "scene: %lld names no scene (%zu)", scene, d->scene_count);
  }
  if (scene >= 0) {
    roots = d->scene_nodes + d->scenes[scene].first_node;
    root_count = d->scenes[scene].node_count;
  }
  /* The stack holds node indices with their parents' matrices. */
  size_t cap = d->node_count + 1, sp = 0, ni = 0, icap = 0;
  long long *stack = malloc(cap * sizeof *stack);
  double *mats = malloc(cap * 16 * sizeof *mats);
  instance *in = NULL;
  gf_status st = GF_OK;
  if (!stack || !mats) {
    st = nomem(r);
    goto out;
  }
  /* Without a scene, every node that is nobody's child is a root. */
  if (scene < 0) {
    child = calloc(d->node_count, 1);
    if (!child) {
      st = nomem(r);
      goto out;
    }
    for (size_t i = 0; i < d->children_count; i++)
      if (d->children[i] >= 0 && (size_t)d->children[i] < d->node_count)
        child[d->children[i]] = 1;
  }
  size_t rcount = scene >= 0 ? root_count : d->node_count;
  for (size_t ri = rcount; ri-- > 0;) {
    long long n = scene >= 0 ? roots[ri] : (long long)ri;
    if (scene < 0 && child[n])
      continue;
    if (n < 0 || (size_t)n >= d->node_count) {
      st = fail(r, GF_ERR_FORMAT, "scenes[%lld].nodes[%zu]: %lld names no node (%zu)", scene, ri,
                n, d->node_count);
      goto out;
    }
    if (sp >= cap) {
      st = fail(r, GF_ERR_FORMAT, "nodes[%lld]: reached twice from the scene", n);
      goto out;
    }
    stack[sp] = n;
    memcpy(mats + 16 * sp, I, sizeof I);
    sp++;
  }
  while (sp > 0) {
    sp--;
    long long n = stack[sp];
    double m[16];
    if (seen[n]) {
      st = fail(r, GF_ERR_FORMAT, "nodes[%lld]: reached twice (a cycle, or two parents)", n);
      goto out;
    }
    seen[n] = 1;
    const gf_gltf_node *node = &d->nodes[n];
    double local[16];
    node_matrix(node, local);
    mat_mul(mats + 16 * sp, local, m);
    if (node->mesh >= 0) {
      if (!grow((void **)&in, &icap, ni + 1, sizeof *in)) {
        st = nomem(r);
        goto out;
      }
      in[ni].mesh = node->mesh;
      memcpy(in[ni].m, m, sizeof m);
      ni++;
    }
    for (size_t c = node->child_count; c-- > 0;) {
      long long k = d->children[node->first_child + c];
      if (k < 0 || (size_t)k >= d->node_count) {
        st = fail(r, GF_ERR_FORMAT, "nodes[%lld].children[%zu]: %lld names no node", n, c, k);
        goto out;
      }
      if (seen[k] || sp >= cap) {
        st = fail(r, GF_ERR_FORMAT, "nodes[%lld]: reached twice (a cycle, or two parents)", k);
        goto out;
      }
      stack[sp] = k;
      memcpy(mats + 16 * sp, m, sizeof m);
      sp++;
    }
  }
out:
  free(child);
  free(seen);
  free(stack);
  free(mats);
  if (st) {
    free(in);
    return st;
  }
  *out = in;
  *count = ni;
  return GF_OK;
}

static const char *const known_required[] = {
    "KHR_draco_mesh_compression", "KHR_mesh_quantization", "EXT_meshopt_compression",
    "KHR_meshopt_compression", "KHR_texture_transform", "KHR_texture_basisu",
    "EXT_texture_webp", "KHR_materials_unlit", "KHR_materials_emissive_strength",
    "KHR_lights_punctual"};

static gf_status pick_mesh(reader *r, const char *sel, long long *out) {
  gf_gltf_doc *d = r->doc;
  char *end;
  errno = 0;
  long long v = strtoll(sel, &end, 10);
  if (*sel && *end == 0 && errno == 0 && isdigit((unsigned char)sel[0])) {
    if (v < 0 || (size_t)v >= d->mesh_count)
      return gf_error_set(r->err, GF_ERR_ARGUMENT, "%s: --mesh %lld: the file has %zu meshes",
                          r->name, v, d->mesh_count);
    *out = v;
    return GF_OK;
  }
  for (size_t i = 0; i < d->mesh_count; i++)
    if (d->meshes[i].name && strcmp(d->meshes[i].name, sel) == 0) {
      *out = (long long)i;
      return GF_OK;
    }
  return gf_error_set(r->err, GF_ERR_ARGUMENT, "%s: --mesh '%s': no mesh of that name",
                      r->name, sel);
}

static gf_status read_doc(reader *r, const gf_mesh_read_options *o, gf_mesh **out) {
  gf_gltf_doc *d = r->doc;
  if (d->buffer_count != r->buffer_count)
    return fail(r, GF_ERR_FORMAT, "buffers: the parser saw %zu buffers, the scan %zu",
                d->buffer_count, r->buffer_count);
  if (d->mesh_count != r->mesh_count)
    return fail(r, GF_ERR_FORMAT, "meshes: the parser saw %zu meshes, the scan %zu",
                d->mesh_count, r->mesh_count);
  for (size_t i = 0, k = 0; i < d->mesh_count; i++) {
    const gf_gltf_mesh *me = &d->meshes[i];
    for (size_t p = 0; p < me->primitive_count; p++, k++) {
      if (k >= r->prim_count || r->prims[k].mesh != i || r->prims[k].prim != p)
        return fail(r, GF_ERR_FORMAT, "meshes[%zu].primitives[%zu]: the parser and the scan "
                    "disagree", i, p);
      d->primitives[me->first_primitive + p].indices = r->prims[k].indices;
    }
  }
  for (size_t i = 0; i < d->extensions_required_count; i++) {
    int known = 0;
    for (size_t k = 0; k < sizeof known_required / sizeof known_required[0]; k++)
      known |= strcmp(d->extensions_required[i], known_required[k]) == 0;
    if (!known)
      return fail(r, GF_ERR_UNSUPPORTED, "extensionsRequired[%zu]: '%.100s' is not supported", i,
                  d->extensions_required[i]);
  }
  gf_status st = check_views(r);
  if (st)
    return st;
  r->decoded = calloc(d->view_count ? d->view_count : 1, sizeof *r->decoded);
  if (!r->decoded)
    return nomem(r);
  instance *in = NULL;
  size_t ni = 0;
  st = collect(r, &in, &ni);
  if (st)
    return st;
  if (o && o->mesh) {
    long long mi = -1;
    st = pick_mesh(r, o->mesh, &mi);
    if (st) {
      free(in);
      return st;
    }
    /* Its first instance in the scene, or the mesh as stored. */
    size_t k = 0;
    while (k < ni && in[k].mesh != mi)
      k++;
    if (k == ni) {
      static const double I[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
      if (!in && !(in = malloc(sizeof *in)))
        return nomem(r);
      memcpy(in[0].m, I, sizeof I);
    } else {
      in[0] = in[k];
    }
    in[0].mesh = mi;
    ni = 1;
  }
  if (ni == 0) {
    free(in);
    return fail(r, GF_ERR_FORMAT, "the default scene has no mesh");
  }
  int any = 0, uv = 0, nrm = 0, col = 0;
  for (size_t k = 0; k < ni; k++) {
    if (in[k].mesh < 0 || (size_t)in[k].mesh >= d->mesh_count) {
      st = fail(r, GF_ERR_FORMAT, "a node names meshes[%lld], which does not exist (%zu)",
                in[k].mesh, d->mesh_count);
      free(in);
      return st;
    }
    attributes_of(r, in[k].mesh, &any, &uv, &nrm, &col);
  }
  r->want_uv = uv;
  r->want_nrm = nrm;
  r->want_col = col;
  for (size_t k = 0; k < ni && !st; k++)
    st = add_mesh(r, in[k].mesh, in[k].m);
  free(in);
  if (st)
    return st;
  gf_mesh *m = NULL;
  st = gf_mesh_create(r->nv, r->nf, (uv ? GF_MESH_UV : 0) | (nrm ? GF_MESH_NORMAL : 0) |
                                        (col ? GF_MESH_COLOR : 0), &m, r->err);
  if (st) {
    gf_error_prefix(r->err, r->name);
    return st;
  }
  if (r->nv) {
    memcpy(m->positions, r->pos, 3 * r->nv * sizeof(double));
    if (uv)
      memcpy(m->uv, r->uv, 2 * r->nv * sizeof(double));
    if (nrm)
      memcpy(m->normals, r->nrm, 3 * r->nv * sizeof(float));
    if (col)
      memcpy(m->colors, r->col, 3 * r->nv * sizeof(float));
  }
  if (r->nf)
    memcpy(m->faces, r->faces, 3 * r->nf * sizeof(uint32_t));
  m->uv_conflicts = r->uv_conflicts;
  *out = m;
  return GF_OK;
}

static void reader_free(reader *r) {
  for (size_t i = 0; r->buffers && i < r->buffer_count; i++) {
    free(r->buffers[i].uri);
    free(r->buffers[i].owned);
  }
  free(r->buffers);
  free(r->prims);
  if (r->decoded)
    for (size_t i = 0; i < r->doc->view_count; i++)
      free(r->decoded[i]);
  free(r->decoded);
  gf__gltf_doc_free(r->doc);
  free(r->pos);
  free(r->uv);
  free(r->nrm);
  free(r->col);
  free(r->faces);
  free(r->hash);
}

gf_status gf__gltf_read(const void *data, size_t size, const char *name, const char *dir,
                        const gf_mesh_read_options *options, size_t max_elements, gf_mesh **out,
                        gf_error *err) {
  *out = NULL;
  reader r = {0};
  r.name = name;
  r.dir = dir;
  r.err = err;
  r.max_elements = max_elements;
  r.max_bytes = options && options->max_bytes ? options->max_bytes : (size_t)4 << 30;
  r.input_size = size;
  r.keep_vertices = options && options->gltf_keep_vertices;
  const char *json = data;
  size_t json_size = size;
  gf_status st = GF_OK;
  if (size >= 4 && memcmp(data, "glTF", 4) == 0) {
    r.is_glb = 1;
    st = glb_split(&r, data, size, &json, &json_size);
  }
  char *text = NULL;
  size_t text_size = 0;
  if (!st)
    st = json_buffers(&r, json, json_size, &text, &text_size);
  if (!st)
    st = load_buffers(&r);
  if (!st)
    st = gf__tinygltf_parse(text, text_size, name, &r.doc, err);
  free(text);
  if (!st)
    st = read_doc(&r, options, out);
  reader_free(&r);
  return st;
}

/* ---- The summary (gf-inspect) ----------------------------------------- */

static void join(char *dst, size_t cap, char *const *names, size_t n) {
  size_t w = 0;
  dst[0] = 0;
  for (size_t i = 0; i < n; i++) {
    size_t l = strlen(names[i]);
    if (w + l + 5 >= cap) {
      snprintf(dst + w, cap - w, "%s...", w ? "," : "");
      return;
    }
    w += (size_t)snprintf(dst + w, cap - w, "%s%s", w ? "," : "", names[i]);
  }
}

gf_status gf_mesh_gltf_summary(const void *data, size_t size, const char *name,
                               gf_gltf_summary *out, gf_error *err) {
  memset(out, 0, sizeof *out);
  reader r = {0};
  r.name = name ? name : "glTF";
  r.err = err;
  r.max_elements = GF_MESH_MAX_ELEMENTS;
  r.max_bytes = (size_t)4 << 30;
  r.input_size = size;
  const char *json = data;
  size_t json_size = size;
  gf_status st = GF_OK;
  if (!data)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: no data", r.name);
  if (size >= 4 && memcmp(data, "glTF", 4) == 0) {
    r.is_glb = 1;
    st = glb_split(&r, data, size, &json, &json_size);
  }
  char *text = NULL;
  size_t text_size = 0;
  if (!st)
    st = json_buffers(&r, json, json_size, &text, &text_size);
  if (!st)
    st = gf__tinygltf_parse(text, text_size, r.name, &r.doc, err);
  free(text);
  instance *in = NULL;
  size_t ni = 0;
  if (!st)
    st = collect(&r, &in, &ni);
  if (!st) {
    gf_gltf_doc *d = r.doc;
    out->meshes = d->mesh_count;
    out->primitives = d->primitive_count;
    out->nodes = d->node_count;
    out->scenes = d->scene_count;
    out->materials = d->material_count;
    out->images = r.image_count;
    out->accessors = d->accessor_count;
    out->buffer_views = d->view_count;
    out->buffers = d->buffer_count;
    out->instances = ni;
    out->binary = r.is_glb;
    for (size_t i = 0; i < d->primitive_count; i++)
      out->draco_primitives += d->primitives[i].has_draco ? 1 : 0;
    for (size_t i = 0; i < d->view_count; i++)
      out->meshopt_views += d->views[i].has_meshopt ? 1 : 0;
    join(out->extensions_used, sizeof out->extensions_used, d->extensions_used,
         d->extensions_used_count);
    join(out->extensions_required, sizeof out->extensions_required, d->extensions_required,
         d->extensions_required_count);
  }
  free(in);
  reader_free(&r);
  return st;
}
