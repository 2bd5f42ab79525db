/* The PLY scanner (mesh_scan.h): any PLY to the canonical binary one. */
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesh_scan.h"

enum ply_type { PT_NONE, PT_I8, PT_U8, PT_I16, PT_U16, PT_I32, PT_U32, PT_F32, PT_F64 };

static enum ply_type ply_type_of(const token *t) {
  static const struct {
    const char *name;
    enum ply_type type;
  } types[] = {{"char", PT_I8},   {"int8", PT_I8},     {"uchar", PT_U8},   {"uint8", PT_U8},
               {"short", PT_I16}, {"int16", PT_I16},   {"ushort", PT_U16}, {"uint16", PT_U16},
               {"int", PT_I32},   {"int32", PT_I32},   {"uint", PT_U32},   {"uint32", PT_U32},
               {"float", PT_F32}, {"float32", PT_F32}, {"double", PT_F64}, {"float64", PT_F64}};
  for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
    if (strlen(types[i].name) == t->n && memcmp(types[i].name, t->p, t->n) == 0)
      return types[i].type;
  return PT_NONE;
}

static size_t ply_size(enum ply_type t) {
  static const size_t sizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return sizes[t];
}

/* What gf keeps of a vertex property: the slot it fills. */
enum {
  ROLE_SKIP = -1,
  ROLE_X = 0, /* 0-2 position, 3-5 normal, 6-7 uv, 8-10 colour */
  ROLE_NX = 3,
  ROLE_U = 6,
  ROLE_RED = 8,
  ROLE_COUNT = 11
};

#define PLY_MAX_ELEMENTS 64
#define PLY_MAX_PROPERTIES 256 /* in all elements together */

typedef struct ply_property {
  enum ply_type type;       /* scalar type, or the list's entry type */
  enum ply_type count_type; /* PT_NONE for a scalar */
  int role;                 /* vertex: ROLE_*; face: 1 for the index list */
  char name[32];
} ply_property;

typedef struct ply_element {
  char name[32];
  uint64_t count;
  size_t line;
  int property_count;
  ply_property *properties; /* into ply_header.pool: an element's are contiguous */
} ply_element;

typedef struct ply_header {
  int format; /* 0 ascii, 1 binary little-endian, 2 binary big-endian */
  int element_count;
  ply_element elements[PLY_MAX_ELEMENTS];
  int pool_count;
  ply_property pool[PLY_MAX_PROPERTIES];
  size_t data_offset, data_line;
} ply_header;

static int vertex_role(const char *name) {
  static const struct {
    const char *name;
    int role;
  } roles[] = {{"x", 0},
               {"y", 1},
               {"z", 2},
               {"nx", 3},
               {"ny", 4},
               {"nz", 5},
               {"u", 6},
               {"v", 7},
               {"s", 6},
               {"t", 7},
               {"texture_u", 6},
               {"texture_v", 7},
               {"texture_s", 6},
               {"texture_t", 7},
               {"red", 8},
               {"green", 9},
               {"blue", 10},
               {"diffuse_red", 8},
               {"diffuse_green", 9},
               {"diffuse_blue", 10}};
  for (size_t i = 0; i < sizeof roles / sizeof roles[0]; i++)
    if (strcmp(roles[i].name, name) == 0)
      return roles[i].role;
  return ROLE_SKIP;
}

static gf_status ply_parse_header(scan *s, ply_header *h) {
  const char *p = s->data, *end = s->data + s->size;
  size_t line = 0;
  int have_format = 0;
  char q[40];
  memset(h, 0, sizeof *h);
  h->format = -1;
  while (p < end) {
    line++;
    const char *eol = memchr(p, '\n', (size_t)(end - p));
    if (!eol)
      break;
    lexer lx = {s->data, p, eol, line, 0};
    p = eol + 1;
    token kw, t[4];
    if (line == 1) {
      if (!scan_lex(&lx, &kw) || kw.n != 3 || memcmp(kw.p, "ply", 3) != 0)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line 1: not a PLY file (no 'ply' magic)",
                            s->name);
      continue;
    }
    if (!scan_lex(&lx, &kw))
      continue; /* blank header line */
#define IS(str) (kw.n == sizeof str - 1 && memcmp(kw.p, str, kw.n) == 0)
    if (IS("comment") || IS("obj_info"))
      continue;
    int nt = 0;
    while (nt < 4 && scan_lex(&lx, &t[nt]))
      nt++;
    if (IS("format")) {
      if (nt != 2)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: malformed format line", s->name,
                            line);
      if (t[0].n == 5 && memcmp(t[0].p, "ascii", 5) == 0)
        h->format = 0;
      else if (t[0].n == 20 && memcmp(t[0].p, "binary_little_endian", 20) == 0)
        h->format = 1;
      else if (t[0].n == 17 && memcmp(t[0].p, "binary_big_endian", 17) == 0)
        h->format = 2;
      else
        return gf_error_set(s->err, GF_ERR_UNSUPPORTED, "%s: line %zu: unknown PLY format %s",
                            s->name, line, scan_quote(&t[0], q));
      if (!(t[1].n >= 1 && t[1].p[0] == '1' && (t[1].n == 1 || t[1].p[1] == '.')))
        return gf_error_set(s->err, GF_ERR_UNSUPPORTED, "%s: line %zu: PLY version %s", s->name,
                            line, scan_quote(&t[1], q));
      have_format = 1;
    } else if (IS("element")) {
      if (nt != 2)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: malformed element line", s->name,
                            line);
      if (h->element_count == PLY_MAX_ELEMENTS)
        return gf_error_set(s->err, GF_ERR_LIMIT, "%s: line %zu: more than %d PLY elements",
                            s->name, line, PLY_MAX_ELEMENTS);
      ply_element *e = &h->elements[h->element_count++];
      int ok;
      long long c = scan_parse_int(t[1].p, t[1].n, &ok);
      if (!ok || c < 0)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: element count %s", s->name, line,
                            scan_quote(&t[1], q));
      e->count = (uint64_t)c;
      e->line = line;
      e->properties = h->pool + h->pool_count;
      snprintf(e->name, sizeof e->name, "%.*s", (int)(t[0].n < 31 ? t[0].n : 31), t[0].p);
    } else if (IS("property")) {
      if (!h->element_count)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: property before any element",
                            s->name, line);
      ply_element *e = &h->elements[h->element_count - 1];
      if (h->pool_count == PLY_MAX_PROPERTIES)
        return gf_error_set(s->err, GF_ERR_LIMIT, "%s: line %zu: more than %d properties", s->name,
                            line, PLY_MAX_PROPERTIES);
      ply_property *pr = &h->pool[h->pool_count++];
      e->property_count++;
      const token *name;
      if (nt == 4 && t[0].n == 4 && memcmp(t[0].p, "list", 4) == 0) {
        pr->count_type = ply_type_of(&t[1]);
        pr->type = ply_type_of(&t[2]);
        if (!pr->count_type || !pr->type)
          return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: unknown type in list %s",
                              s->name, line, scan_quote(&t[3], q));
        if (pr->count_type == PT_F32 || pr->count_type == PT_F64)
          return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: list count of float type",
                              s->name, line);
        name = &t[3];
      } else if (nt == 2) {
        pr->type = ply_type_of(&t[0]);
        if (!pr->type)
          return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: unknown property type %s",
                              s->name, line, scan_quote(&t[0], q));
        name = &t[1];
      } else {
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: malformed property line", s->name,
                            line);
      }
      snprintf(pr->name, sizeof pr->name, "%.*s", (int)(name->n < 31 ? name->n : 31), name->p);
    } else if (IS("end_header")) {
      if (!have_format)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: no format line in the header",
                            s->name, line);
      h->data_offset = (size_t)(p - s->data);
      h->data_line = line + 1;
      return GF_OK;
    } else {
      return gf_error_set(s->err, GF_ERR_FORMAT,
                          "%s: line %zu: unknown header keyword %s (is end_header missing?)",
                          s->name, line, scan_quote(&kw, q));
    }
#undef IS
  }
  return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: the header has no end_header", s->name,
                      line);
}

/* Reads one binary PLY value (the caller has checked the bytes are there). */
static double ply_get(const unsigned char *b, enum ply_type t, int big) {
  unsigned char c[8];
  size_t n = ply_size(t);
  for (size_t i = 0; i < n; i++)
    c[i] = big ? b[n - 1 - i] : b[i];
  /* The bytes, in host order now, read as the type (C11 allows reading a
   * union member other than the one last stored). */
  union {
    int16_t i16;
    uint16_t u16;
    int32_t i32;
    uint32_t u32;
    float f32;
    double f64;
  } u;
  memcpy(&u, c, n);
  switch (t) {
  case PT_I8: return (int8_t)c[0];
  case PT_U8: return c[0];
  case PT_I16: return u.i16;
  case PT_U16: return u.u16;
  case PT_I32: return u.i32;
  case PT_U32: return u.u32;
  case PT_F32: return u.f32;
  case PT_F64: return u.f64;
  case PT_NONE: break;
  }
  return 0;
}

/* A colour channel to 8 bits: integer types hold 0..2^bits-1, float types
 * 0..1 (what OpenMesh assumes). */
static unsigned char ply_color(double v, enum ply_type t) {
  double unit;
  switch (t) {
  case PT_U16:
  case PT_I16: unit = v / 65535.0; break;
  case PT_F32:
  case PT_F64: unit = v; break;
  default: unit = v / 255.0; break; /* 8- and 32-bit integers: 0..255 */
  }
  if (!(unit > 0))
    return 0;
  if (unit >= 1)
    return 255;
  return (unsigned char)lround(unit * 255.0);
}

/* The reading position in the PLY body, binary or ASCII. */
typedef struct ply_reader {
  scan *s;
  const ply_header *h;
  size_t pos; /* binary: byte offset */
  lexer lx;   /* ascii */
  token last; /* ascii: last token, for messages */
  /* Where the reader is, for messages (formatted only on error). */
  const ply_element *element;
  uint64_t index;
  const char *property;
} ply_reader;

static const char *ply_what(const ply_reader *r, char buf[128]) {
  snprintf(buf, 128, "property '%s' of %s %llu", r->property, r->element->name,
           (unsigned long long)r->index);
  return buf;
}

/* Reads one value of type t into *v. ASCII values are parsed as the type
 * says: integers must be integers, floats go through strtof/strtod. */
static gf_status ply_value(ply_reader *r, enum ply_type t, double *v, float *fv) {
  scan *s = r->s;
  char q[40], what[128];
  if (r->h->format) {
    size_t n = ply_size(t);
    if (s->size - r->pos < n)
      return gf_error_set(s->err, GF_ERR_FORMAT, "%s: byte %zu: truncated in %s", s->name, r->pos,
                          ply_what(r, what));
    *v = ply_get((const unsigned char *)s->data + r->pos, t, r->h->format == 2);
    *fv = (float)*v; /* exact for float32 (and for NaN); rounds a double like OpenMesh */
    r->pos += n;
    return GF_OK;
  }
  if (!scan_lex(&r->lx, &r->last))
    return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: the file ends in %s", s->name,
                        r->lx.line, ply_what(r, what));
  if (t == PT_F32 || t == PT_F64) {
    if (scan_parse_real(r->last.p, r->last.n, v, fv) == NUM_BAD)
      return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: %s is not a number (in %s)",
                          s->name, r->last.line, scan_quote(&r->last, q), ply_what(r, what));
    if (t == PT_F64)
      *fv = (float)*v; /* OpenMesh rounds doubles to float */
    return GF_OK;
  }
  int ok;
  long long i = scan_parse_int(r->last.p, r->last.n, &ok);
  static const long long lo[] = {0, -128, 0, -32768, 0, -2147483648LL, 0};
  static const long long hi[] = {0, 127, 255, 32767, 65535, 2147483647LL, 4294967295LL};
  if (!ok || i < lo[t] || i > hi[t])
    return gf_error_set(s->err, GF_ERR_FORMAT,
                        "%s: line %zu: %s is not an integer of its type (in %s)", s->name,
                        r->last.line, scan_quote(&r->last, q), ply_what(r, what));
  *v = (double)i;
  *fv = (float)i;
  return GF_OK;
}

static size_t ply_where(const ply_reader *r) {
  return r->h->format ? r->pos : r->last.line;
}

#define PLY_AT(r) ((r)->h->format ? "byte" : "line")

/* Skips one instance of a property the reader does not keep. */
static gf_status ply_skip(ply_reader *r, const ply_property *pr) {
  char what[128];
  double v;
  float f;
  gf_status st;
  uint64_t n = 1;
  if (pr->count_type) {
    if ((st = ply_value(r, pr->count_type, &v, &f)))
      return st;
    if (v < 0)
      return gf_error_set(r->s->err, GF_ERR_FORMAT, "%s: %s %zu: negative list length in %s",
                          r->s->name, PLY_AT(r), ply_where(r), ply_what(r, what));
    n = (uint64_t)v;
    if (r->h->format) {
      /* Skip a whole binary list at once: its length must fit the file. */
      uint64_t need = n * ply_size(pr->type);
      if (need > r->s->size - r->pos)
        return gf_error_set(r->s->err, GF_ERR_FORMAT,
                            "%s: byte %zu: a list of %llu values runs past the end (in %s)",
                            r->s->name, r->pos, (unsigned long long)n, ply_what(r, what));
      r->pos += (size_t)need;
      return GF_OK;
    }
  }
  for (uint64_t i = 0; i < n; i++)
    if ((st = ply_value(r, pr->type, &v, &f)))
      return st;
  return GF_OK;
}

/* What the scan keeps of a PLY header: the vertex and face elements, the
 * vertex attributes present as a whole, and the face's index list. */
typedef struct ply_layout {
  int vi, fi; /* element indices; fi = -1 without faces */
  const ply_element *ve, *fe;
  int has_n, has_uv, has_c;
} ply_layout;

/* Finds the elements and gives every property its role. */
static gf_status ply_layout_of(scan *s, ply_header *h, ply_layout *lay) {
  gf_status st = GF_OK;
  int vi = -1, fi = -1;
  for (int i = 0; i < h->element_count; i++) {
    if (strcmp(h->elements[i].name, "vertex") == 0 && vi < 0)
      vi = i;
    if (strcmp(h->elements[i].name, "face") == 0 && fi < 0)
      fi = i;
  }
  if (vi < 0)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: the PLY header has no vertex element", s->name);
  if (fi >= 0 && fi < vi)
    SCAN_FAIL(GF_ERR_UNSUPPORTED, "%s: line %zu: the face element comes before the vertex element",
              s->name, h->elements[fi].line);
  ply_element *ve = &h->elements[vi], *fe = fi >= 0 ? &h->elements[fi] : NULL;
  if (ve->count > s->max_elements)
    SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: %llu vertices exceed the limit of %zu", s->name,
              ve->line, (unsigned long long)ve->count, s->max_elements);
  if (fe && fe->count > s->max_elements)
    SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: %llu faces exceed the limit of %zu", s->name, fe->line,
              (unsigned long long)fe->count, s->max_elements);
  if (ve->count == 0)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: the PLY file holds no vertices", s->name);

  /* Vertex roles: each kept slot once; partial normals, uv or colours are
   * skipped as a whole. */
  int slot[ROLE_COUNT];
  for (int k = 0; k < ROLE_COUNT; k++)
    slot[k] = -1;
  for (int i = 0; i < ve->property_count; i++) {
    ply_property *pr = &ve->properties[i];
    pr->role = pr->count_type ? ROLE_SKIP : vertex_role(pr->name);
    if (pr->role == ROLE_SKIP)
      continue;
    if (slot[pr->role] >= 0)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: vertex property '%s' appears twice", s->name, pr->name);
    slot[pr->role] = i;
  }
  for (int k = 0; k < 3; k++)
    if (slot[k] < 0)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: the vertex element has no '%c' property", s->name,
                ve->line, "xyz"[k]);
  int has_n = slot[3] >= 0 && slot[4] >= 0 && slot[5] >= 0;
  int has_uv = slot[6] >= 0 && slot[7] >= 0;
  int has_c = slot[8] >= 0 && slot[9] >= 0 && slot[10] >= 0;
  for (int i = 0; i < ve->property_count; i++) {
    ply_property *pr = &ve->properties[i];
    if ((pr->role >= 3 && pr->role <= 5 && !has_n) || (pr->role >= 6 && pr->role <= 7 && !has_uv) ||
        (pr->role >= 8 && !has_c))
      pr->role = ROLE_SKIP;
  }
  if (fe) {
    int index_prop = -1;
    for (int i = 0; i < fe->property_count; i++) {
      ply_property *pr = &fe->properties[i];
      if (pr->count_type && index_prop < 0 &&
          (strcmp(pr->name, "vertex_indices") == 0 || strcmp(pr->name, "vertex_index") == 0)) {
        if (pr->type == PT_F32 || pr->type == PT_F64)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: vertex indices of float type", s->name);
        pr->role = 1;
        index_prop = i;
      } else {
        pr->role = ROLE_SKIP;
      }
    }
    if (index_prop < 0)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: the face element has no vertex_indices list", s->name,
                fe->line);
  }
  *lay = (ply_layout){vi, fi, ve, fe, has_n, has_uv, has_c};
done:
  return st;
}

/* A body must hold at least a byte (binary) or two characters (ASCII) per
 * scalar: absurd counts are refused before anything is walked. */
static gf_status ply_check_counts(scan *s, const ply_header *h, const ply_layout *lay) {
  size_t body = s->size - h->data_offset;
  uint64_t min_bytes = 0;
  for (int i = 0; i <= (lay->fe ? lay->fi : lay->vi); i++) {
    const ply_element *e = &h->elements[i];
    uint64_t per = 0;
    for (int k = 0; k < e->property_count; k++) {
      const ply_property *pr = &e->properties[k];
      per += h->format ? ply_size(pr->count_type ? pr->count_type : pr->type) : 2;
    }
    if (per && e->count > (UINT64_MAX - min_bytes) / per) {
      min_bytes = UINT64_MAX;
      break;
    }
    min_bytes += per * e->count;
  }
  if (min_bytes > (uint64_t)body + 1)
    return gf_error_set(
        s->err, GF_ERR_FORMAT,
        "%s: line %zu: the header's element counts need at least %llu bytes of data, the file has "
        "%zu",
        s->name, lay->fe ? lay->fe->line : lay->ve->line, (unsigned long long)min_bytes, body);
  return GF_OK;
}

/* The canonical file's header, with room reserved for its body. */
static gf_status ply_start_output(scan *s, const ply_layout *lay, bytes *out) {
  const ply_element *ve = lay->ve, *fe = lay->fe;
  char head[512];
  int hn =
      snprintf(head, sizeof head,
               "ply\nformat binary_little_endian 1.0\nelement vertex %llu\n"
               "property float x\nproperty float y\nproperty float z\n%s%s%s"
               "element face %llu\nproperty list int uint vertex_indices\nend_header\n",
               (unsigned long long)ve->count,
               lay->has_n ? "property float nx\nproperty float ny\nproperty float nz\n" : "",
               lay->has_uv ? "property float u\nproperty float v\n" : "",
               lay->has_c ? "property uchar red\nproperty uchar green\nproperty uchar blue\n" : "",
               (unsigned long long)(fe ? fe->count : 0));
  assert(hn > 0 && (size_t)hn < sizeof head);
  /* Capped: the counts are only bounded by the file size so far. */
  uint64_t want =
      (uint64_t)hn +
      ve->count * (12 + (lay->has_n ? 12 : 0) + (lay->has_uv ? 8 : 0) + (lay->has_c ? 3 : 0)) +
      (fe ? fe->count * 16 : 0) + 1;
  uint64_t cap = 4 * (uint64_t)s->size + 4096;
  if (want > cap)
    want = cap;
  if (gf_array_grow((void **)&out->p, &out->cap, (size_t)want, 1) || put(out, head, (size_t)hn))
    return scan_nomem(s);
  return GF_OK;
}

/* Skips every property of one instance of an element gf does not keep. */
static gf_status ply_skip_instance(ply_reader *r, const ply_element *e) {
  gf_status st;
  for (int k = 0; k < e->property_count; k++) {
    r->property = e->properties[k].name;
    if ((st = ply_skip(r, &e->properties[k])))
      return st;
  }
  return GF_OK;
}

/* One vertex: its position for the scan, its kept slots for OpenMesh. */
static gf_status ply_read_vertex(ply_reader *r, const ply_layout *lay, bytes *out) {
  scan *s = r->s;
  const ply_element *e = lay->ve;
  float f[ROLE_COUNT] = {0};
  enum ply_type types[ROLE_COUNT] = {0};
  double d[ROLE_COUNT] = {0};
  gf_status st;
  for (int k = 0; k < e->property_count; k++) {
    const ply_property *pr = &e->properties[k];
    r->property = pr->name;
    if (pr->role == ROLE_SKIP)
      st = ply_skip(r, pr);
    else if (!(st = ply_value(r, pr->type, &d[pr->role], &f[pr->role])))
      types[pr->role] = pr->type;
    if (st)
      return st;
  }
  gf_mesh *m = s->mesh;
  if (m) {
    /* Direct: the mesh as OpenMesh's read of the canonical file gives it
     * (float32 normals and uv, 8-bit colours over 255), with the binary64
     * positions the restore would put back. */
    size_t i = (size_t)r->index;
    memcpy(m->positions + 3 * i, d, 3 * sizeof *d);
    if (lay->has_n)
      memcpy(m->normals + 3 * i, f + ROLE_NX, 3 * sizeof *f);
    if (lay->has_uv)
      m->uv[2 * i] = f[ROLE_U], m->uv[2 * i + 1] = f[ROLE_U + 1];
    if (lay->has_c)
      for (int k = 0; k < 3; k++)
        m->colors[3 * i + (size_t)k] = ply_color(d[ROLE_RED + k], types[ROLE_RED + k]) / 255.0f;
    return GF_OK;
  }
  if ((st = scan_add_pos(s, d)))
    return st;
  /* x y z, then nx ny nz and u v where present: the canonical header's order. */
  for (int k = 0; k < ROLE_RED; k++) {
    int kept = k < ROLE_NX || (k < ROLE_U ? lay->has_n : lay->has_uv);
    if (kept && put_f32(out, f[k]))
      return scan_nomem(s);
  }
  if (lay->has_c) {
    unsigned char c[3];
    for (int k = 0; k < 3; k++)
      c[k] = ply_color(d[ROLE_RED + k], types[ROLE_RED + k]);
    if (put(out, c, 3))
      return scan_nomem(s);
  }
  return GF_OK;
}

/* One face: its index list goes to OpenMesh as stored (OpenMesh fans it). */
static gf_status ply_read_face(ply_reader *r, const ply_layout *lay, bytes *out, uint32_t **corners,
                               size_t *corner_cap) {
  scan *s = r->s;
  const ply_element *e = lay->fe;
  unsigned long long i = (unsigned long long)r->index;
  int binary = r->h->format != 0;
  gf_status st = GF_OK;
  for (int k = 0; k < e->property_count; k++) {
    const ply_property *pr = &e->properties[k];
    r->property = pr->name;
    if (pr->role != 1) {
      if ((st = ply_skip(r, pr)))
        return st;
      continue;
    }
    double v;
    float fv;
    if ((st = ply_value(r, pr->count_type, &v, &fv)))
      return st;
    size_t at = ply_where(r);
    if (v < 3)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: %s %zu: face %llu has %.0f vertices, fewer than 3", s->name,
                PLY_AT(r), at, i, v);
    uint64_t n = (uint64_t)v;
    if (binary && n * ply_size(pr->type) > s->size - r->pos)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: byte %zu: face %llu of %llu vertices runs past the end",
                s->name, r->pos, i, (unsigned long long)n);
    if (!binary && n > s->size)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu claims %llu vertices", s->name, at, i,
                (unsigned long long)n);
    if (s->triangles + (n - 2) > s->max_elements)
      SCAN_FAIL(GF_ERR_LIMIT, "%s: %s %zu: more than %zu faces", s->name, PLY_AT(r), at,
                s->max_elements);
    if (gf_array_grow((void **)corners, corner_cap, (size_t)n, sizeof **corners))
      return scan_nomem(s);
    for (uint64_t c = 0; c < n; c++) {
      if ((st = ply_value(r, pr->type, &v, &fv)))
        return st;
      if (v < 0 || v >= (double)lay->ve->count)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: %s %zu: face %llu names vertex %.0f of %llu", s->name,
                  PLY_AT(r), ply_where(r), i, v, (unsigned long long)lay->ve->count);
      (*corners)[c] = (uint32_t)v;
    }
    s->triangles += (size_t)n - 2;
    if (s->mesh) {
      /* Direct: the fan OpenMesh's importer makes. */
      for (uint64_t c = 1; c + 1 < n; c++)
        if ((st = scan_add_tri(s, (*corners)[0], (*corners)[c], (*corners)[c + 1])))
          return st;
      continue;
    }
    if (put_u32(out, (uint32_t)n))
      return scan_nomem(s);
    for (uint64_t c = 0; c < n; c++)
      if (put_u32(out, (*corners)[c]))
        return scan_nomem(s);
  }
done:
  return st;
}

gf_status scan_ply(scan *s) {
  bytes out = {0};
  uint32_t *corners = NULL;
  size_t corner_cap = 0;
  ply_layout lay = {0};
  gf_status st;
  ply_header *h = calloc(1, sizeof *h);
  if (!h)
    return scan_nomem(s);
  if ((st = ply_parse_header(s, h)) || (st = ply_layout_of(s, h, &lay)) ||
      (st = ply_check_counts(s, h, &lay)))
    goto done;
  if (!s->reference) {
    /* Direct: the vertex count is bounded by the file's size now. */
    unsigned attr = (lay.has_n ? GF_MESH_NORMAL : 0) | (lay.has_uv ? GF_MESH_UV : 0) |
                    (lay.has_c ? GF_MESH_COLOR : 0);
    if ((st = gf_mesh_create((size_t)lay.ve->count, 0, attr, &s->mesh, s->err))) {
      gf_error_prefix(s->err, s->name);
      goto done;
    }
  } else if ((st = ply_start_output(s, &lay, &out))) {
    goto done;
  }
  ply_reader r = {s,
                  h,
                  h->data_offset,
                  {s->data, s->data + h->data_offset, s->data + s->size, h->data_line, 0},
                  {0},
                  NULL,
                  0,
                  NULL};
  for (int ei = 0; ei <= (lay.fe ? lay.fi : lay.vi); ei++) {
    const ply_element *e = &h->elements[ei];
    if (!e->property_count)
      continue; /* nothing to read, whatever the count */
    r.element = e;
    for (uint64_t i = 0; i < e->count; i++) {
      r.index = i;
      if (ei == lay.vi)
        st = ply_read_vertex(&r, &lay, &out);
      else if (ei == lay.fi)
        st = ply_read_face(&r, &lay, &out, &corners, &corner_cap);
      else
        st = ply_skip_instance(&r, e);
      if (st)
        goto done;
    }
  }
  s->vertices = (size_t)lay.ve->count;
  if (s->mesh)
    scan_give_tris(s, s->mesh);
  else
    scan_take(s, &out);
done:
  free(out.p);
  free(corners);
  free(h);
  return st;
}
