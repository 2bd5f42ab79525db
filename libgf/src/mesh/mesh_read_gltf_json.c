/* glTF steps 1 and 2 (mesh_read_gltf.h): the GLB container and the strict
 * JSON scan that rewrites buffers, indices and images for tinygltf. */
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

#define MAX_DEPTH 64

/* ---- 1. The GLB container --------------------------------------------- */

gf_status gltf_glb_split(reader *r, const unsigned char *d, size_t size, const char **json,
                         size_t *json_size) {
  if (size < 20)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "byte 0: a GLB file of %zu bytes is shorter than its headers", size);
  uint32_t version = rd32(d + 4), length = rd32(d + 8);
  if (version != 2)
    return gltf_fail(r, GF_ERR_UNSUPPORTED, "byte 4: GLB version %u (only 2 is read)", version);
  if (length != size)
    return gltf_fail(r, GF_ERR_FORMAT, "byte 8: the GLB header says %u bytes, the file has %zu",
                     length, size);
  uint32_t jlen = rd32(d + 12), jtype = rd32(d + 16);
  if (jtype != 0x4E4F534Au)
    return gltf_fail(r, GF_ERR_FORMAT, "byte 16: the first GLB chunk is not JSON");
  if (jlen == 0 || (uint64_t)jlen > size - 20)
    return gltf_fail(r, GF_ERR_FORMAT, "byte 12: JSON chunk of %u bytes runs past the end (%zu)",
                     jlen, size);
  *json = (const char *)d + 20;
  *json_size = jlen;
  size_t at = 20 + (size_t)jlen;
  at = (at + 3) & ~(size_t)3;
  int chunk = 1;
  while (at < size) {
    if (size - at < 8)
      return gltf_fail(r, GF_ERR_FORMAT, "byte %zu: a truncated GLB chunk header", at);
    uint32_t clen = rd32(d + at), ctype = rd32(d + at + 4);
    if ((uint64_t)clen > size - at - 8)
      return gltf_fail(r, GF_ERR_FORMAT, "byte %zu: GLB chunk %d of %u bytes runs past the end", at,
                       chunk, clen);
    if (ctype == 0x004E4942u) {
      if (chunk != 1)
        return gltf_fail(r, GF_ERR_FORMAT, "byte %zu: a BIN chunk that is not the second chunk",
                         at);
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
  return gltf_fail(j->r, GF_ERR_FORMAT, "JSON byte %zu: %s", j->at, what);
}

static void json_ws(json *j) {
  while (j->at < j->n &&
         (j->s[j->at] == ' ' || j->s[j->at] == '\t' || j->s[j->at] == '\n' || j->s[j->at] == '\r'))
    j->at++;
}

/* Consumes c when it comes next. */
static int json_eat(json *j, char c) {
  if (j->at < j->n && j->s[j->at] == c) {
    j->at++;
    return 1;
  }
  return 0;
}

/* After a member or element: *more = 1 for ',' (another follows), 0 for
 * `close` (the object or array ends); anything else is an error. */
static gf_status json_next(json *j, char close, int *more) {
  json_ws(j);
  if (json_eat(j, ',')) {
    *more = 1;
    return GF_OK;
  }
  *more = 0;
  if (json_eat(j, close))
    return GF_OK;
  return json_fail(j, close == '}' ? "',' or '}' expected" : "',' or ']' expected");
}

static gf_status json_value(json *j, int depth);

/* Counts the elements of the array at j->at ('['), leaving j->at on what
 * follows the last one (']' when well formed). */
static gf_status json_count(json *j, int depth, size_t *count) {
  j->at++;
  json_ws(j);
  if (j->at < j->n && j->s[j->at] != ']')
    for (;;) {
      gf_status st = json_value(j, depth + 1);
      if (st)
        return st;
      ++*count;
      json_ws(j);
      if (!json_eat(j, ','))
        break;
    }
  return GF_OK;
}

int gltf_hexval(int c) {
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
      return gltf_nomem(j->r);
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
      int h = gltf_hexval((unsigned char)j->s[j->at + (size_t)k]);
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
typedef gf_status (*member_fn)(json *j, const char *key, size_t key_len, int has_escape, void *user,
                               int depth);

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
    int more;
    if (st || (st = json_next(j, '}', &more)) || !more)
      return st;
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
      int more;
      if (st || (st = json_next(j, ']', &more)) || !more)
        return st;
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
      return gltf_fail(r, GF_ERR_FORMAT, "buffers[%zu]: two \"uri\" members", *(size_t *)user);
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
      return gltf_fail(r, GF_ERR_FORMAT, "buffers[%zu]: two \"byteLength\" members",
                       *(size_t *)user);
    b->length_at = j->at;
    gf_status st = json_number(j);
    if (st)
      return st;
    b->length_end = j->at;
    uint64_t v = 0;
    for (size_t i = b->length_at; i < b->length_end; i++) {
      char c = j->s[i];
      if (!isdigit((unsigned char)c) || v > (UINT64_MAX - 9) / 10)
        return gltf_fail(r, GF_ERR_FORMAT, "buffers[%zu].byteLength: not a non-negative integer",
                         *(size_t *)user);
      v = v * 10 + (uint64_t)(c - '0');
    }
    if (v < 1 || v > (uint64_t)SIZE_MAX / 2)
      return gltf_fail(r, GF_ERR_FORMAT, "buffers[%zu].byteLength: %llu is out of range",
                       *(size_t *)user, (unsigned long long)v);
    b->byte_length = (size_t)v;
    return GF_OK;
  }
  return json_value(j, depth + 1);
}

/* Calls begin (when non-NULL) and then json_object(member) on each element
 * of an array of objects. */
typedef gf_status (*begin_fn)(json *j, void *user, size_t index);

static gf_status json_objects(json *j, int depth, const char *what, begin_fn begin,
                              member_fn member, void *user) {
  if (depth > MAX_DEPTH)
    return json_fail(j, "nested more than 64 deep");
  if (j->at >= j->n || j->s[j->at] != '[')
    return gltf_fail(j->r, GF_ERR_FORMAT, "%s: not an array", what);
  j->at++;
  json_ws(j);
  if (j->at < j->n && j->s[j->at] == ']') {
    j->at++;
    return GF_OK;
  }
  for (size_t index = 0;; index++) {
    json_ws(j);
    if (j->at >= j->n || j->s[j->at] != '{')
      return gltf_fail(j->r, GF_ERR_FORMAT, "%s[%zu]: not an object", what, index);
    gf_status st = begin ? begin(j, user, index) : GF_OK;
    if (!st)
      st = json_object(j, depth + 1, member, user);
    int more;
    if (st || (st = json_next(j, ']', &more)) || !more)
      return st;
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
  if (gf_array_grow((void **)&r->prims, &r->prim_cap, r->prim_count + 1, sizeof *r->prims))
    return gltf_nomem(r);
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
    return gltf_fail(r, GF_ERR_FORMAT, "meshes[%zu].primitives[%zu]: two \"indices\" members",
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
    return gltf_fail(r, GF_ERR_FORMAT, "meshes[%zu].primitives[%zu].indices: not an accessor index",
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
    return gltf_fail(j->r, GF_ERR_FORMAT, "meshes[%zu]: two \"primitives\" members", ms->mesh);
  ms->seen_primitives = 1;
  char what[48];
  snprintf(what, sizeof what, "meshes[%zu].primitives", ms->mesh);
  return json_objects(j, depth + 1, what, prim_begin, prim_member, ms);
}

static gf_status image_begin(json *j, void *user, size_t index) {
  reader *r = j->r;
  (void)user;
  if (gf_array_grow((void **)&r->images, &r->image_cap, index + 1, sizeof *r->images))
    return gltf_nomem(r);
  r->images[index] = (struct scanned_image){NULL, NULL, -1};
  r->image_count = index + 1;
  return GF_OK;
}

/* An image's uri, mimeType and bufferView, for mesh_read_gltf_image.c. */
static gf_status image_member(json *j, const char *key, size_t klen, int esc, void *user,
                              int depth) {
  reader *r = j->r;
  size_t i = r->image_count - 1;
  struct scanned_image *im = &r->images[i];
  (void)user;
  int uri = !esc && key_is(key, klen, "uri"), mime = !esc && key_is(key, klen, "mimeType");
  if (uri || mime) {
    char **dst = uri ? &im->uri : &im->mime_type;
    if (*dst)
      return gltf_fail(r, GF_ERR_FORMAT, "images[%zu]: two \"%s\" members", i,
                       uri ? "uri" : "mimeType");
    return json_string(j, dst);
  }
  if (esc || !key_is(key, klen, "bufferView"))
    return json_value(j, depth + 1);
  if (im->view != -1)
    return gltf_fail(r, GF_ERR_FORMAT, "images[%zu]: two \"bufferView\" members", i);
  size_t at = j->at;
  gf_status st = json_number(j);
  if (st)
    return st;
  long long v = 0;
  for (size_t k = at; k < j->at && v >= 0; k++)
    v = isdigit((unsigned char)j->s[k]) && v <= 1000000000000LL ? v * 10 + (j->s[k] - '0') : -2;
  im->view = v;
  return GF_OK;
}

static gf_status top_member(json *j, const char *key, size_t klen, int esc, void *user, int depth) {
  reader *r = j->r;
  scan_state *ss = user;
  if (esc)
    return json_fail(j, "an escaped key in the top-level object");
  if (key_is(key, klen, "images")) {
    if (r->images_key_at)
      return json_fail(j, "two \"images\" members");
    r->images_key_at = (size_t)(key - j->s) - 1;
    return json_objects(j, depth + 1, "images", image_begin, image_member, NULL);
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
    return gltf_fail(r, GF_ERR_FORMAT, "buffers: not an array");
  /* Count first (a bound for the allocation), then scan each. */
  size_t start = j->at;
  size_t count = 0;
  gf_status counted = json_count(j, depth, &count);
  if (counted)
    return counted;
  if (j->at >= j->n || j->s[j->at] != ']')
    return json_fail(j, "',' or ']' expected");
  size_t end = j->at + 1;
  r->buffers = calloc(count ? count : 1, sizeof *r->buffers);
  if (!r->buffers)
    return gltf_nomem(r);
  r->buffer_count = count;
  j->at = start + 1;
  for (size_t i = 0; i < count; i++) {
    json_ws(j);
    if (j->s[j->at] != '{')
      return gltf_fail(r, GF_ERR_FORMAT, "buffers[%zu]: not an object", i);
    r->buffers[i].object_at = j->at + 1;
    gf_status st = json_object(j, depth + 2, buffer_member, &i);
    if (st)
      return st;
    if (!r->buffers[i].length_end)
      return gltf_fail(r, GF_ERR_FORMAT, "buffers[%zu]: no byteLength", i);
    json_ws(j);
    j->at++; /* ',' or ']' */
  }
  j->at = end;
  return GF_OK;
}

/* Scans the whole JSON and writes the text tinygltf parses. */
gf_status gltf_json_buffers(reader *r, const char *s, size_t n, char **out, size_t *out_size) {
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
    return gltf_nomem(r);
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
    return gltf_nomem(r);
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
