/* Mesh input (gf/mesh.h): format names, sniffing, and the checks that stand
 * between an untrusted file and the C++ readers (mesh_io_adapter.h).
 *
 * OpenMesh's readers parse the OBJ, PLY, OFF and STL files, but they trust
 * their input: a PLY header without end_header loops forever, a header count
 * of 10^12 or a face of 4 billion corners turns into a huge loop or
 * allocation, an unknown list property desynchronises the binary reader, the
 * text readers silently zero or drop any value iostreams cannot parse (nan,
 * inf, 1e39), the OBJ reader opens the files `mtllib` names and quietly
 * removes repeated corners from faces, the OFF reader ignores comments and
 * reads header flags only from files it opens itself, and the STL reader
 * keys a std::map on coordinates (undefined order for NaN).
 *
 * So each format is scanned here first, completely and strictly, in one pass
 * over the bytes, with the line or byte offset of every problem; every count
 * is checked against the file's size and the element limit before anything
 * is allocated for it. The scan then hands OpenMesh an input it reads
 * correctly:
 *   OBJ  the same text, with `mtllib`/`usemtl`/`vc` lines and trailing
 *        comments blanked, faces that repeat a vertex blanked (added back
 *        afterwards exactly as stored) and non-finite coordinates replaced
 *        by 0 (restored afterwards);
 *   PLY  a canonical binary little-endian PLY holding only what gf keeps
 *        (x y z, nx ny nz, u v, red green blue as float32/uchar, the faces),
 *        whatever the input's encoding, types and extra elements;
 *   OFF  a canonical ASCII OFF (comments gone, one record a line, face
 *        colours dropped, non-finite coordinates as 0 and restored);
 *   STL  binary STL (ASCII is converted).
 * After the read, the counts OpenMesh produced are checked against the scan.
 */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_io_adapter.h"
#include "mesh_io_gltf.h"

/* ---- Names and sniffing ---------------------------------------------- */

const char *gf_mesh_format_name(gf_mesh_format format) {
  switch (format) {
  case GF_MESH_FORMAT_OBJ: return "obj";
  case GF_MESH_FORMAT_PLY: return "ply";
  case GF_MESH_FORMAT_OFF: return "off";
  case GF_MESH_FORMAT_STL: return "stl";
  case GF_MESH_FORMAT_DRACO: return "drc";
  case GF_MESH_FORMAT_GLTF: return "gltf";
  case GF_MESH_FORMAT_AUTO: break;
  }
  return "auto";
}

static int name_is(const char *a, const char *b) {
  for (; *a && *b; a++, b++)
    if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
      return 0;
  return *a == *b;
}

gf_mesh_format gf_mesh_format_from_name(const char *name, int *ok) {
  static const struct {
    const char *name;
    gf_mesh_format format;
  } names[] = {{"obj", GF_MESH_FORMAT_OBJ},   {"ply", GF_MESH_FORMAT_PLY},
               {"off", GF_MESH_FORMAT_OFF},   {"stl", GF_MESH_FORMAT_STL},
               {"drc", GF_MESH_FORMAT_DRACO}, {"draco", GF_MESH_FORMAT_DRACO},
               {"gltf", GF_MESH_FORMAT_GLTF}, {"glb", GF_MESH_FORMAT_GLTF},
               {"auto", GF_MESH_FORMAT_AUTO}};
  if (ok)
    *ok = 0;
  if (!name)
    return GF_MESH_FORMAT_AUTO;
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (name_is(name, names[i].name)) {
      if (ok)
        *ok = 1;
      return names[i].format;
    }
  return GF_MESH_FORMAT_AUTO;
}

gf_mesh_format gf_mesh_format_from_path(const char *path) {
  if (!path)
    return GF_MESH_FORMAT_AUTO;
  const char *slash = strrchr(path, '/');
  const char *dot = strrchr(slash ? slash + 1 : path, '.');
  if (!dot || !dot[1])
    return GF_MESH_FORMAT_AUTO;
  int ok;
  gf_mesh_format f = gf_mesh_format_from_name(dot + 1, &ok);
  return ok && !name_is(dot + 1, "auto") ? f : GF_MESH_FORMAT_AUTO;
}

static int is_space(int c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
static int is_ws(int c) {
  return is_space(c) || c == '\n';
}

static int starts_with(const char *p, const char *end, const char *s) {
  size_t n = strlen(s);
  return (size_t)(end - p) >= n && memcmp(p, s, n) == 0;
}

/* The header keyword of OFF and its variants: [ST][C][N][4][n]OFF. Returns
 * its length when `p` starts with one followed by white space or the end. */
static size_t off_keyword(const char *p, const char *end) {
  const char *q = p;
  if (end - q >= 2 && q[0] == 'S' && q[1] == 'T')
    q += 2;
  if (q < end && *q == 'C')
    q++;
  if (q < end && *q == 'N')
    q++;
  if (q < end && *q == '4')
    q++;
  if (q < end && *q == 'n')
    q++;
  if (!starts_with(q, end, "OFF"))
    return 0;
  q += 3;
  if (q < end && !is_ws((unsigned char)*q))
    return 0;
  return (size_t)(q - p);
}

/* OBJ statement keywords (the full list of the OBJ spec, plus OpenMesh's vc). */
static int obj_keyword(const char *s, size_t n) {
  static const char *const kw[] = {
      "v",      "vt",         "vn",        "vp",     "f",        "l",        "p",    "o",
      "g",      "s",          "usemtl",    "mtllib", "cstype",   "deg",      "bmat", "step",
      "curv",   "curv2",      "surf",      "parm",   "trim",     "hole",     "scrv", "sp",
      "end",    "con",        "mg",        "bevel",  "c_interp", "d_interp", "lod",  "usemap",
      "maplib", "shadow_obj", "trace_obj", "ctech",  "stech",    "vc",       "call", "csh"};
  for (size_t i = 0; i < sizeof kw / sizeof kw[0]; i++)
    if (strlen(kw[i]) == n && memcmp(kw[i], s, n) == 0)
      return 1;
  return 0;
}

/* OBJ has no magic: it is OBJ when the first lines (up to 64 KiB or 64
 * statements) are text, every statement starts with an OBJ keyword and one of
 * them is geometry. */
static int sniff_obj(const unsigned char *d, size_t size) {
  size_t limit = size < 65536 ? size : 65536;
  int statements = 0, geometry = 0;
  size_t i = 0;
  while (i < limit && statements < 64) {
    while (i < limit && is_space(d[i]))
      i++;
    if (i < limit && d[i] != '\n' && d[i] != '#') {
      size_t k = i;
      while (k < limit && !is_ws(d[k]))
        k++;
      if (k == limit && limit < size)
        break; /* keyword cut by the window */
      if (!obj_keyword((const char *)d + i, k - i))
        return 0;
      statements++;
      if (d[i] == 'v' || d[i] == 'f')
        geometry = 1;
    }
    for (; i < limit && d[i] != '\n'; i++)
      if (d[i] == 0 || (d[i] < 0x20 && !is_space(d[i])))
        return 0;
    i++;
  }
  return geometry;
}

gf_mesh_format gf_mesh_format_sniff(const void *data, size_t size) {
  const unsigned char *d = data;
  const char *c = data, *end = c + size;
  if (!data || size == 0)
    return GF_MESH_FORMAT_AUTO;
  if (starts_with(c, end, "DRACO"))
    return GF_MESH_FORMAT_DRACO;
  if (gf__gltf_sniff(data, size)) /* the GLB magic, or JSON with "asset" */
    return GF_MESH_FORMAT_GLTF;
  if (starts_with(c, end, "ply\n") || starts_with(c, end, "ply\r\n"))
    return GF_MESH_FORMAT_PLY;
  /* A binary STL's size is fixed by its count, whatever its 80-byte header
   * says (some start with "solid"). */
  if (size >= 84) {
    uint64_t n =
        (uint64_t)d[80] | (uint64_t)d[81] << 8 | (uint64_t)d[82] << 16 | (uint64_t)d[83] << 24;
    if (84 + 50 * n == (uint64_t)size)
      return GF_MESH_FORMAT_STL;
  }
  /* OFF may be preceded by comment lines and white space. */
  const char *p = c;
  for (;;) {
    while (p < end && is_ws((unsigned char)*p))
      p++;
    if (p < end && *p == '#') {
      while (p < end && *p != '\n')
        p++;
      continue;
    }
    break;
  }
  if (off_keyword(p, end))
    return GF_MESH_FORMAT_OFF;
  if (starts_with(c, end, "solid") && (size == 5 || is_ws(d[5])))
    return GF_MESH_FORMAT_STL;
  if (sniff_obj(d, size))
    return GF_MESH_FORMAT_OBJ;
  return GF_MESH_FORMAT_AUTO;
}

/* ---- Shared scanning tools ------------------------------------------- */

typedef struct patch {
  size_t vertex;
  int component;
  double value;
} patch;

typedef struct repeat {
  size_t at;  /* index of the triangle it goes before, among OpenMesh's */
  size_t len; /* its triangles */
} repeat;

typedef struct scan {
  const char *name;
  const char *data;
  size_t size;
  size_t max_elements;
  gf_error *err;
  /* What OpenMesh is handed. */
  char *input;
  size_t input_size;
  /* Expected results. */
  size_t vertices, triangles;
  /* Non-finite coordinates OpenMesh cannot parse from text: restored after. */
  patch *patches;
  size_t patch_count, patch_cap;
  /* Every vertex's position as the scan parsed it, in binary64, in file
   * order (OBJ, OFF, PLY): OpenMesh parses float32, and these replace its
   * positions after the read. 24 bytes a vertex, as the mesh itself. */
  double *pos;
  size_t pos_count, pos_cap; /* in vertices */
  /* OBJ: faces that repeat a vertex, blanked for OpenMesh and put back
   * afterwards: where each one's fan goes, and their triangles. */
  repeat *repeats;
  uint32_t *repeat_tris;
  size_t repeat_count, repeat_cap, repeat_tri_count, repeat_tri_cap;
  size_t obj_colored_lines;
} scan;

static void scan_free(scan *s) {
  free(s->input);
  free(s->pos);
  free(s->patches);
  free(s->repeats);
  free(s->repeat_tris);
}

/* Grows *p to hold at least `need` elements of `elem` bytes. */
static int grow(void **p, size_t *cap, size_t need, size_t elem) {
  if (need <= *cap)
    return 1;
  size_t n = *cap ? *cap : 16;
  while (n < need)
    n *= 2;
  if (n > SIZE_MAX / elem)
    return 0;
  void *q = realloc(*p, n * elem);
  if (!q)
    return 0;
  *p = q;
  *cap = n;
  return 1;
}

static gf_status nomem(scan *s) {
  return gf_error_set(s->err, GF_ERR_NOMEM, "%s: out of memory", s->name);
}

static gf_status add_pos(scan *s, const double p[3]) {
  if (!grow((void **)&s->pos, &s->pos_cap, s->pos_count + 1, 3 * sizeof(double)))
    return nomem(s);
  memcpy(s->pos + 3 * s->pos_count++, p, 3 * sizeof(double));
  return GF_OK;
}

static gf_status add_patch(scan *s, size_t vertex, int component, double value) {
  if (!grow((void **)&s->patches, &s->patch_cap, s->patch_count + 1, sizeof(patch)))
    return nomem(s);
  s->patches[s->patch_count++] = (patch){vertex, component, value};
  return GF_OK;
}

/* Numbers as libstdc++'s `>> float` reads them, which is what OpenMesh's text
 * readers use. A token is a number only when all of it is one; `nan`, `inf`
 * and `infinity` (any case, signed) and decimals beyond float's range are
 * NUM_NONFINITE: iostreams fail on them, so they are patched in afterwards. */
enum { NUM_BAD, NUM_FINITE, NUM_NONFINITE };

/* *f gets the float iostreams would read; *d, when d is not NULL, the
 * double (strtod's: finite for a decimal beyond float's range but within
 * double's; for nan and inf the float's value). */
static int parse_real(const char *s, size_t n, double *d, float *f) {
  char buf[256];
  if (n == 0 || n >= sizeof buf)
    return NUM_BAD;
  memcpy(buf, s, n);
  buf[n] = 0;
  const char *q = buf;
  int neg = 0;
  if (*q == '+' || *q == '-')
    neg = *q++ == '-';
  if (name_is(q, "nan")) {
    *f = NAN;
    if (d)
      *d = NAN;
    return NUM_NONFINITE;
  }
  if (name_is(q, "inf") || name_is(q, "infinity")) {
    *f = neg ? -INFINITY : INFINITY;
    if (d)
      *d = *f;
    return NUM_NONFINITE;
  }
  int digits = 0;
  while (isdigit((unsigned char)*q))
    q++, digits++;
  if (*q == '.') {
    q++;
    while (isdigit((unsigned char)*q))
      q++, digits++;
  }
  if (!digits)
    return NUM_BAD;
  if (*q == 'e' || *q == 'E') {
    q++;
    if (*q == '+' || *q == '-')
      q++;
    if (!isdigit((unsigned char)*q))
      return NUM_BAD;
    while (isdigit((unsigned char)*q))
      q++;
  }
  if (*q)
    return NUM_BAD;
  *f = strtof(buf, NULL);
  if (isinf(*f)) {
    /* iostreams fail where float overflows: the token is patched in. */
    if (d)
      *d = strtod(buf, NULL);
    return NUM_NONFINITE;
  }
  if (d)
    *d = strtod(buf, NULL);
  return NUM_FINITE;
}

/* A decimal integer, optionally signed; *ok = 0 when it is not one or its
 * magnitude exceeds 2^62 (no count or index gets near that). */
static long long parse_int(const char *s, size_t n, int *ok) {
  size_t i = 0;
  int neg = 0;
  *ok = 0;
  if (i < n && (s[i] == '+' || s[i] == '-'))
    neg = s[i++] == '-';
  if (i == n)
    return 0;
  long long v = 0;
  for (; i < n; i++) {
    if (!isdigit((unsigned char)s[i]))
      return 0;
    if (v > ((long long)1 << 62) / 10)
      return 0;
    v = v * 10 + (s[i] - '0');
  }
  *ok = 1;
  return neg ? -v : v;
}

/* A text token with the line it is on. */
typedef struct token {
  const char *p;
  size_t n;
  size_t line;
  size_t offset;
} token;

typedef struct lexer {
  const char *begin, *p, *end;
  size_t line;
  int hash_comments; /* '#' starts a comment to the end of the line (OFF) */
} lexer;

/* The next token, across lines. Returns 0 at the end of the input. */
static int lex_next(lexer *lx, token *t) {
  for (;;) {
    while (lx->p < lx->end && is_ws((unsigned char)*lx->p)) {
      if (*lx->p == '\n')
        lx->line++;
      lx->p++;
    }
    if (lx->hash_comments && lx->p < lx->end && *lx->p == '#') {
      while (lx->p < lx->end && *lx->p != '\n')
        lx->p++;
      continue;
    }
    break;
  }
  if (lx->p >= lx->end)
    return 0;
  t->p = lx->p;
  t->line = lx->line;
  t->offset = (size_t)(lx->p - lx->begin);
  while (lx->p < lx->end && !is_ws((unsigned char)*lx->p) && !(lx->hash_comments && *lx->p == '#'))
    lx->p++;
  t->n = (size_t)(lx->p - t->p);
  return 1;
}

/* Skips to the start of the next line. */
static void lex_skip_line(lexer *lx) {
  while (lx->p < lx->end && *lx->p != '\n')
    lx->p++;
  if (lx->p < lx->end) {
    lx->p++;
    lx->line++;
  }
}

/* A token quoted for a message: at most 24 characters. */
static const char *quote(const token *t, char buf[40]) {
  size_t n = t->n > 24 ? 24 : t->n;
  size_t k = 0;
  buf[k++] = '\'';
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)t->p[i];
    buf[k++] = (c >= 0x20 && c < 0x7f) ? (char)c : '?';
  }
  if (t->n > n)
    buf[k++] = '.', buf[k++] = '.', buf[k++] = '.';
  buf[k++] = '\'';
  buf[k] = 0;
  return buf;
}

static gf_status no_nul(scan *s, const char *label) {
  const char *z = memchr(s->data, 0, s->size);
  if (!z)
    return GF_OK;
  return gf_error_set(s->err, GF_ERR_FORMAT, "%s: byte %zu: a NUL byte in a text %s file", s->name,
                      (size_t)(z - s->data), label);
}

/* A growable byte buffer for the canonical inputs. */
typedef struct bytes {
  unsigned char *p;
  size_t n, cap;
} bytes;

static inline int put(bytes *b, const void *src, size_t n) {
  if (b->n + n + 1 > b->cap && !grow((void **)&b->p, &b->cap, b->n + n + 1, 1))
    return 0;
  memcpy(b->p + b->n, src, n);
  b->n += n;
  b->p[b->n] = 0;
  return 1;
}

static int put_u32(bytes *b, uint32_t v) {
  unsigned char c[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                        (unsigned char)(v >> 24)};
  return put(b, c, 4);
}

static int put_f32(bytes *b, float f) {
  uint32_t u;
  memcpy(&u, &f, 4);
  return put_u32(b, u);
}

/* ---- OBJ --------------------------------------------------------------- */

/* One corner of an OBJ face: "v", "v/vt", "v//vn" or "v/vt/vn". Returns 1,
 * 0 when malformed, -1 for an index 0 (OBJ counts from 1). */
static int obj_corner(const token *t, long long idx[3], int has[3]) {
  const char *p = t->p, *end = t->p + t->n;
  for (int k = 0; k < 3; k++) {
    has[k] = 0;
    idx[k] = 0;
  }
  for (int k = 0; k < 3; k++) {
    const char *q = p;
    while (q < end && *q != '/')
      q++;
    if (q > p) {
      int ok;
      idx[k] = parse_int(p, (size_t)(q - p), &ok);
      if (!ok)
        return 0;
      if (idx[k] == 0)
        return -1;
      has[k] = 1;
    } else if (k == 0) {
      return 0;
    }
    if (q == end)
      return 1;
    p = q + 1;
    if (k == 2)
      return 0; /* a fourth component */
  }
  return 1;
}

/* Resolves an OBJ index (1-based, or negative from the last element so far). */
static long long obj_resolve(long long i, size_t so_far) {
  return i > 0 ? i - 1 : (long long)so_far + i;
}

static gf_status obj_add_repeat(scan *s, const uint32_t *corners, size_t n) {
  size_t t = n - 2;
  if (!grow((void **)&s->repeats, &s->repeat_cap, s->repeat_count + 1, sizeof *s->repeats) ||
      !grow((void **)&s->repeat_tris, &s->repeat_tri_cap, 3 * (s->repeat_tri_count + t),
            sizeof *s->repeat_tris))
    return nomem(s);
  s->repeats[s->repeat_count++] = (repeat){s->triangles, t};
  for (size_t k = 1; k + 1 < n; k++) {
    uint32_t *tri = s->repeat_tris + 3 * s->repeat_tri_count++;
    tri[0] = corners[0], tri[1] = corners[k], tri[2] = corners[k + 1];
  }
  return GF_OK;
}

static int cmp_u32(const void *a, const void *b) {
  uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
  return x < y ? -1 : x > y;
}

static int has_repeat(const uint32_t *c, size_t n, uint32_t *tmp) {
  if (n <= 32) {
    for (size_t i = 0; i < n; i++)
      for (size_t j = i + 1; j < n; j++)
        if (c[i] == c[j])
          return 1;
    return 0;
  }
  memcpy(tmp, c, n * sizeof *c);
  qsort(tmp, n, sizeof *tmp, cmp_u32);
  for (size_t i = 1; i < n; i++)
    if (tmp[i] == tmp[i - 1])
      return 1;
  return 0;
}

static gf_status scan_obj(scan *s) {
  gf_status st = no_nul(s, "OBJ");
  if (st)
    return st;
  s->input = malloc(s->size + 1);
  if (!s->input)
    return nomem(s);
  memcpy(s->input, s->data, s->size);
  s->input[s->size] = 0;
  s->input_size = s->size;

  size_t nv = 0, nvt = 0, nvn = 0;
  /* Forward references are legal (OpenMesh reads every v before any f), so
   * the largest positive index is checked at the end. */
  long long max_v = 0, max_vt = 0, max_vn = 0;
  size_t max_v_line = 0, max_vt_line = 0, max_vn_line = 0;
  uint32_t *corners = NULL, *tmp = NULL;
  size_t corner_cap = 0, tmp_cap = 0;
  char q[40];

  const char *p = s->data, *end = s->data + s->size;
  size_t line = 0;
#define FAIL(status, ...)                                                                          \
  do {                                                                                             \
    st = gf_error_set(s->err, status, __VA_ARGS__);                                                \
    goto done;                                                                                     \
  } while (0)
  while (p < end) {
    line++;
    const char *eol = memchr(p, '\n', (size_t)(end - p));
    if (!eol)
      eol = end;
    lexer lx = {s->data, p, eol, line, 0};
    token tok[8], kw;
    p = eol < end ? eol + 1 : end;
    if (!lex_next(&lx, &kw) || kw.p[0] == '#')
      continue;
    /* A token starting with '#' ends the statement: blank the rest of the
     * line for OpenMesh, which would read it as data. */
    const char *hash = NULL;
    for (const char *c = kw.p + kw.n; c < eol; c++)
      if (*c == '#' && is_space((unsigned char)c[-1])) {
        hash = c;
        break;
      }
    if (hash) {
      memset(s->input + (hash - s->data), ' ', (size_t)(eol - hash));
      lx.end = hash;
    }
    char *copy_kw = s->input + (kw.p - s->data);
#define KW(str) (kw.n == sizeof str - 1 && memcmp(kw.p, str, kw.n) == 0)
    if (KW("v")) {
      int nt = 0;
      while (nt < 8 && lex_next(&lx, &tok[nt]))
        nt++;
      if (nt < 3)
        FAIL(GF_ERR_FORMAT, "%s: line %zu: a vertex needs 3 coordinates, this one has %d", s->name,
             line, nt);
      if (nv >= s->max_elements)
        FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu vertices", s->name, line, s->max_elements);
      double xyz[3];
      for (int k = 0; k < 3; k++) {
        float f;
        int kind = parse_real(tok[k].p, tok[k].n, &xyz[k], &f);
        if (kind == NUM_BAD)
          FAIL(GF_ERR_FORMAT, "%s: line %zu: coordinate %s is not a number", s->name, line,
               quote(&tok[k], q));
        if (kind == NUM_NONFINITE) {
          if ((st = add_patch(s, nv, k, f)))
            goto done;
          char *c = s->input + (tok[k].p - s->data);
          memset(c, ' ', tok[k].n);
          c[0] = '0';
        }
      }
      /* OpenMesh takes tokens 4-6 as a colour when all three parse. */
      if (nt >= 6) {
        for (int k = 3; k < 6; k++) {
          float f;
          if (parse_real(tok[k].p, tok[k].n, NULL, &f) != NUM_FINITE)
            FAIL(GF_ERR_FORMAT, "%s: line %zu: vertex colour %s is not a finite number", s->name,
                 line, quote(&tok[k], q));
        }
        s->obj_colored_lines++;
      }
      if ((st = add_pos(s, xyz)))
        goto done;
      nv++;
    } else if (KW("vt") || KW("vn")) {
      int need = KW("vt") ? 2 : 3, nt = 0;
      while (nt < need && lex_next(&lx, &tok[nt]))
        nt++;
      if (nt < need)
        FAIL(GF_ERR_FORMAT, "%s: line %zu: '%.*s' needs %d values, this one has %d", s->name, line,
             (int)kw.n, kw.p, need, nt);
      for (int k = 0; k < need; k++) {
        float f;
        int kind = parse_real(tok[k].p, tok[k].n, NULL, &f);
        if (kind != NUM_FINITE)
          FAIL(GF_ERR_FORMAT, "%s: line %zu: %s value %s is not a finite number", s->name, line,
               need == 2 ? "texture coordinate" : "normal", quote(&tok[k], q));
      }
      if (need == 2) {
        if (++nvt > s->max_elements)
          FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu texture coordinates", s->name, line,
               s->max_elements);
      } else if (++nvn > s->max_elements) {
        FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu normals", s->name, line, s->max_elements);
      }
    } else if (KW("f")) {
      size_t n = 0;
      token t;
      while (lex_next(&lx, &t)) {
        long long idx[3];
        int has[3];
        int corner = obj_corner(&t, idx, has);
        if (corner < 0)
          FAIL(GF_ERR_FORMAT, "%s: line %zu: face corner %s holds index 0 (OBJ counts from 1)",
               s->name, line, quote(&t, q));
        if (!corner)
          FAIL(GF_ERR_FORMAT, "%s: line %zu: face corner %s is not v, v/vt, v//vn or v/vt/vn",
               s->name, line, quote(&t, q));
        long long v = obj_resolve(idx[0], nv);
        if (v < 0)
          FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld names no vertex (%zu so far)", s->name,
               line, idx[0], nv);
        if (idx[0] > max_v)
          max_v = idx[0], max_v_line = line;
        if (has[1]) {
          if (obj_resolve(idx[1], nvt) < 0)
            FAIL(GF_ERR_FORMAT,
                 "%s: line %zu: texture index %lld names no texture coordinate (%zu so far)",
                 s->name, line, idx[1], nvt);
          if (idx[1] > max_vt)
            max_vt = idx[1], max_vt_line = line;
        }
        if (has[2]) {
          if (obj_resolve(idx[2], nvn) < 0)
            FAIL(GF_ERR_FORMAT, "%s: line %zu: normal index %lld names no normal (%zu so far)",
                 s->name, line, idx[2], nvn);
          if (idx[2] > max_vn)
            max_vn = idx[2], max_vn_line = line;
        }
        if (v >= (long long)s->max_elements)
          FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld is beyond any vertex", s->name, line,
               idx[0]);
        if (!grow((void **)&corners, &corner_cap, n + 1, sizeof *corners)) {
          st = nomem(s);
          goto done;
        }
        corners[n++] = (uint32_t)v;
      }
      if (n < 3)
        FAIL(GF_ERR_FORMAT, "%s: line %zu: a face needs at least 3 vertices, this one has %zu",
             s->name, line, n);
      if (s->triangles + s->repeat_tri_count + (n - 2) > s->max_elements)
        FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu faces", s->name, line, s->max_elements);
      if (!grow((void **)&tmp, &tmp_cap, n, sizeof *tmp)) {
        st = nomem(s);
        goto done;
      }
      if (has_repeat(corners, n, tmp)) {
        /* OpenMesh would drop the repeats; keep the face as stored. */
        if ((st = obj_add_repeat(s, corners, n)))
          goto done;
        *copy_kw = '#';
      } else {
        s->triangles += n - 2;
      }
    } else if (KW("mtllib") || KW("usemtl") || KW("vc")) {
      /* OpenMesh would open the material file (any path, relative to the
       * working directory when reading from memory); gf uses no materials. */
      *copy_kw = '#';
    }
#undef KW
  }
  if (max_v > (long long)nv)
    FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld names no vertex (%zu in the file)", s->name,
         max_v_line, max_v, nv);
  if (max_vt > (long long)nvt)
    FAIL(GF_ERR_FORMAT,
         "%s: line %zu: texture index %lld names no texture coordinate (%zu in the file)", s->name,
         max_vt_line, max_vt, nvt);
  if (max_vn > (long long)nvn)
    FAIL(GF_ERR_FORMAT, "%s: line %zu: normal index %lld names no normal (%zu in the file)",
         s->name, max_vn_line, max_vn, nvn);
  if (nv == 0)
    FAIL(GF_ERR_FORMAT, "%s: no vertices: not an OBJ mesh", s->name);
  s->vertices = nv;
  st = GF_OK;
done:
  free(corners);
  free(tmp);
  return st;
}

/* ---- PLY --------------------------------------------------------------- */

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
      if (!lex_next(&lx, &kw) || kw.n != 3 || memcmp(kw.p, "ply", 3) != 0)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line 1: not a PLY file (no 'ply' magic)",
                            s->name);
      continue;
    }
    if (!lex_next(&lx, &kw))
      continue; /* blank header line */
#define IS(str) (kw.n == sizeof str - 1 && memcmp(kw.p, str, kw.n) == 0)
    if (IS("comment") || IS("obj_info"))
      continue;
    int nt = 0;
    while (nt < 4 && lex_next(&lx, &t[nt]))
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
                            s->name, line, quote(&t[0], q));
      if (!(t[1].n >= 1 && t[1].p[0] == '1' && (t[1].n == 1 || t[1].p[1] == '.')))
        return gf_error_set(s->err, GF_ERR_UNSUPPORTED, "%s: line %zu: PLY version %s", s->name,
                            line, quote(&t[1], q));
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
      long long c = parse_int(t[1].p, t[1].n, &ok);
      if (!ok || c < 0)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: element count %s", s->name, line,
                            quote(&t[1], q));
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
                              s->name, line, quote(&t[3], q));
        if (pr->count_type == PT_F32 || pr->count_type == PT_F64)
          return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: list count of float type",
                              s->name, line);
        name = &t[3];
      } else if (nt == 2) {
        pr->type = ply_type_of(&t[0]);
        if (!pr->type)
          return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: unknown property type %s",
                              s->name, line, quote(&t[0], q));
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
                          s->name, line, quote(&kw, q));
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
  switch (t) {
  case PT_I8: return (int8_t)c[0];
  case PT_U8: return c[0];
  case PT_I16: {
    int16_t v;
    memcpy(&v, c, 2);
    return v;
  }
  case PT_U16: {
    uint16_t v;
    memcpy(&v, c, 2);
    return v;
  }
  case PT_I32: {
    int32_t v;
    memcpy(&v, c, 4);
    return v;
  }
  case PT_U32: {
    uint32_t v;
    memcpy(&v, c, 4);
    return v;
  }
  case PT_F32: {
    float v;
    memcpy(&v, c, 4);
    return v;
  }
  case PT_F64: {
    double v;
    memcpy(&v, c, 8);
    return v;
  }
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
  if (!lex_next(&r->lx, &r->last))
    return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: the file ends in %s", s->name,
                        r->lx.line, ply_what(r, what));
  if (t == PT_F32 || t == PT_F64) {
    if (parse_real(r->last.p, r->last.n, v, fv) == NUM_BAD)
      return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: %s is not a number (in %s)",
                          s->name, r->last.line, quote(&r->last, q), ply_what(r, what));
    if (t == PT_F64)
      *fv = (float)*v; /* OpenMesh rounds doubles to float */
    return GF_OK;
  }
  int ok;
  long long i = parse_int(r->last.p, r->last.n, &ok);
  static const long long lo[] = {0, -128, 0, -32768, 0, -2147483648LL, 0};
  static const long long hi[] = {0, 127, 255, 32767, 65535, 2147483647LL, 4294967295LL};
  if (!ok || i < lo[t] || i > hi[t])
    return gf_error_set(s->err, GF_ERR_FORMAT,
                        "%s: line %zu: %s is not an integer of its type (in %s)", s->name,
                        r->last.line, quote(&r->last, q), ply_what(r, what));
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

static gf_status scan_ply(scan *s) {
  ply_header *h = calloc(1, sizeof *h);
  if (!h)
    return nomem(s);
  bytes out = {0};
  uint32_t *corners = NULL;
  size_t corner_cap = 0;
  gf_status st = ply_parse_header(s, h);
  if (st)
    goto done;

  int vi = -1, fi = -1;
  for (int i = 0; i < h->element_count; i++) {
    if (strcmp(h->elements[i].name, "vertex") == 0 && vi < 0)
      vi = i;
    if (strcmp(h->elements[i].name, "face") == 0 && fi < 0)
      fi = i;
  }
  if (vi < 0)
    FAIL(GF_ERR_FORMAT, "%s: the PLY header has no vertex element", s->name);
  if (fi >= 0 && fi < vi)
    FAIL(GF_ERR_UNSUPPORTED, "%s: line %zu: the face element comes before the vertex element",
         s->name, h->elements[fi].line);
  ply_element *ve = &h->elements[vi], *fe = fi >= 0 ? &h->elements[fi] : NULL;
  if (ve->count > s->max_elements)
    FAIL(GF_ERR_LIMIT, "%s: line %zu: %llu vertices exceed the limit of %zu", s->name, ve->line,
         (unsigned long long)ve->count, s->max_elements);
  if (fe && fe->count > s->max_elements)
    FAIL(GF_ERR_LIMIT, "%s: line %zu: %llu faces exceed the limit of %zu", s->name, fe->line,
         (unsigned long long)fe->count, s->max_elements);
  if (ve->count == 0)
    FAIL(GF_ERR_FORMAT, "%s: the PLY file holds no vertices", s->name);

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
      FAIL(GF_ERR_FORMAT, "%s: vertex property '%s' appears twice", s->name, pr->name);
    slot[pr->role] = i;
  }
  for (int k = 0; k < 3; k++)
    if (slot[k] < 0)
      FAIL(GF_ERR_FORMAT, "%s: line %zu: the vertex element has no '%c' property", s->name,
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
  int index_prop = -1;
  if (fe) {
    for (int i = 0; i < fe->property_count; i++) {
      ply_property *pr = &fe->properties[i];
      if (pr->count_type && index_prop < 0 &&
          (strcmp(pr->name, "vertex_indices") == 0 || strcmp(pr->name, "vertex_index") == 0)) {
        if (pr->type == PT_F32 || pr->type == PT_F64)
          FAIL(GF_ERR_FORMAT, "%s: vertex indices of float type", s->name);
        pr->role = 1;
        index_prop = i;
      } else {
        pr->role = ROLE_SKIP;
      }
    }
    if (index_prop < 0)
      FAIL(GF_ERR_FORMAT, "%s: line %zu: the face element has no vertex_indices list", s->name,
           fe->line);
  }

  /* A body must hold at least a byte (binary) or two characters (ASCII) per
   * scalar: reject absurd counts before walking. */
  size_t body = s->size - h->data_offset;
  uint64_t min_bytes = 0;
  for (int i = 0; i <= (fe ? fi : vi); i++) {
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
    FAIL(GF_ERR_FORMAT,
         "%s: line %zu: the header's element counts need at least %llu bytes of data, the file has "
         "%zu",
         s->name, fe ? fe->line : ve->line, (unsigned long long)min_bytes, body);

  /* The canonical file OpenMesh reads. */
  char head[512];
  int hn = snprintf(head, sizeof head,
                    "ply\nformat binary_little_endian 1.0\nelement vertex %llu\n"
                    "property float x\nproperty float y\nproperty float z\n%s%s%s"
                    "element face %llu\nproperty list int uint vertex_indices\nend_header\n",
                    (unsigned long long)ve->count,
                    has_n ? "property float nx\nproperty float ny\nproperty float nz\n" : "",
                    has_uv ? "property float u\nproperty float v\n" : "",
                    has_c ? "property uchar red\nproperty uchar green\nproperty uchar blue\n" : "",
                    (unsigned long long)(fe ? fe->count : 0));
  /* Reserve what the canonical file needs for triangles (capped: the counts
   * are only bounded by the file size so far). */
  {
    uint64_t want = (uint64_t)hn +
                    ve->count * (12 + (has_n ? 12 : 0) + (has_uv ? 8 : 0) + (has_c ? 3 : 0)) +
                    (fe ? fe->count * 16 : 0) + 1;
    uint64_t cap = 4 * (uint64_t)s->size + 4096;
    if (want > cap)
      want = cap;
    if (!grow((void **)&out.p, &out.cap, (size_t)want, 1))
      goto oom;
  }
  if (!put(&out, head, (size_t)hn))
    goto oom;

  ply_reader r = {s,
                  h,
                  h->data_offset,
                  {s->data, s->data + h->data_offset, s->data + s->size, h->data_line, 0},
                  {0},
                  NULL,
                  0,
                  NULL};
  for (int ei = 0; ei <= (fe ? fi : vi); ei++) {
    const ply_element *e = &h->elements[ei];
    if (!e->property_count)
      continue; /* nothing to read, whatever the count */
    r.element = e;
    for (uint64_t i = 0; i < e->count; i++) {
      r.index = i;
      if (ei == vi) {
        float f[ROLE_COUNT] = {0};
        enum ply_type types[ROLE_COUNT] = {0};
        double d[ROLE_COUNT] = {0};
        for (int k = 0; k < e->property_count; k++) {
          const ply_property *pr = &e->properties[k];
          r.property = pr->name;
          if (pr->role == ROLE_SKIP) {
            if ((st = ply_skip(&r, pr)))
              goto done;
            continue;
          }
          if ((st = ply_value(&r, pr->type, &d[pr->role], &f[pr->role])))
            goto done;
          types[pr->role] = pr->type;
        }
        if ((st = add_pos(s, d)))
          goto done;
        for (int k = 0; k < 3; k++)
          if (!put_f32(&out, f[k]))
            goto oom;
        if (has_n)
          for (int k = 3; k < 6; k++)
            if (!put_f32(&out, f[k]))
              goto oom;
        if (has_uv)
          for (int k = 6; k < 8; k++)
            if (!put_f32(&out, f[k]))
              goto oom;
        if (has_c) {
          unsigned char c[3];
          for (int k = 0; k < 3; k++)
            c[k] = ply_color(d[8 + k], types[8 + k]);
          if (!put(&out, c, 3))
            goto oom;
        }
      } else if (ei == fi) {
        for (int k = 0; k < e->property_count; k++) {
          const ply_property *pr = &e->properties[k];
          r.property = pr->name;
          if (pr->role != 1) {
            if ((st = ply_skip(&r, pr)))
              goto done;
            continue;
          }
          double v;
          float fv;
          if ((st = ply_value(&r, pr->count_type, &v, &fv)))
            goto done;
          size_t at = ply_where(&r);
          if (v < 3)
            FAIL(GF_ERR_FORMAT, "%s: %s %zu: face %llu has %.0f vertices, fewer than 3", s->name,
                 PLY_AT(&r), at, (unsigned long long)i, v);
          uint64_t n = (uint64_t)v;
          if (h->format && n * ply_size(pr->type) > s->size - r.pos)
            FAIL(GF_ERR_FORMAT, "%s: byte %zu: face %llu of %llu vertices runs past the end",
                 s->name, r.pos, (unsigned long long)i, (unsigned long long)n);
          if (!h->format && n > s->size)
            FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu claims %llu vertices", s->name, at,
                 (unsigned long long)i, (unsigned long long)n);
          if (s->triangles + (n - 2) > s->max_elements)
            FAIL(GF_ERR_LIMIT, "%s: %s %zu: more than %zu faces", s->name, PLY_AT(&r), at,
                 s->max_elements);
          if (!grow((void **)&corners, &corner_cap, (size_t)n, sizeof *corners))
            goto oom;
          for (uint64_t c = 0; c < n; c++) {
            if ((st = ply_value(&r, pr->type, &v, &fv)))
              goto done;
            if (v < 0 || v >= (double)ve->count)
              FAIL(GF_ERR_FORMAT, "%s: %s %zu: face %llu names vertex %.0f of %llu", s->name,
                   PLY_AT(&r), ply_where(&r), (unsigned long long)i, v,
                   (unsigned long long)ve->count);
            corners[c] = (uint32_t)v;
          }
          if (!put_u32(&out, (uint32_t)n))
            goto oom;
          for (uint64_t c = 0; c < n; c++)
            if (!put_u32(&out, corners[c]))
              goto oom;
          s->triangles += (size_t)n - 2;
        }
      } else {
        for (int k = 0; k < e->property_count; k++) {
          r.property = e->properties[k].name;
          if ((st = ply_skip(&r, &e->properties[k])))
            goto done;
        }
      }
    }
  }
  s->vertices = (size_t)ve->count;
  s->input = (char *)out.p;
  s->input_size = out.n;
  out.p = NULL;
  st = GF_OK;
  goto done;
oom:
  st = nomem(s);
done:
  free(out.p);
  free(corners);
  free(h);
  return st;
}

/* ---- OFF --------------------------------------------------------------- */

static gf_status scan_off(scan *s) {
  gf_status st;
  lexer lx = {s->data, s->data, s->data + s->size, 1, 1};
  token t;
  char q[40];
  bytes out = {0};
  if (!lex_next(&lx, &t))
    return gf_error_set(s->err, GF_ERR_FORMAT, "%s: an empty file", s->name);
  size_t kn = off_keyword(t.p, t.p + t.n);
  if (!kn || kn != t.n)
    return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: not an OFF file (%s)", s->name,
                        t.line, quote(&t, q));
  int st_uv = t.p[0] == 'S', normals = 0;
  for (size_t i = st_uv ? 2 : 0; i < t.n - 3; i++) {
    if (t.p[i] == '4' || t.p[i] == 'n')
      return gf_error_set(s->err, GF_ERR_UNSUPPORTED,
                          "%s: line %zu: %s (homogeneous or n-dimensional) is not supported",
                          s->name, t.line, quote(&t, q));
    if (t.p[i] == 'N')
      normals = 1;
  }
  size_t header_line = t.line;
  unsigned long long count[3] = {0, 0, 0};
  for (int k = 0; k < 3; k++) {
    const char *before = lx.p;
    size_t before_line = lx.line;
    if (!lex_next(&lx, &t))
      return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: the file ends in the header",
                          s->name, lx.line);
    if (k == 0 && t.line == header_line && t.n == 6 && memcmp(t.p, "BINARY", 6) == 0)
      return gf_error_set(s->err, GF_ERR_UNSUPPORTED, "%s: line %zu: binary OFF is not supported",
                          s->name, t.line);
    if (k == 2 && t.line != before_line) {
      /* No edge count: the next line holds the first vertex. */
      lx.p = before;
      lx.line = before_line;
      break;
    }
    int ok;
    long long v = parse_int(t.p, t.n, &ok);
    if (!ok || v < 0)
      return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: %s count %s is not a count",
                          s->name, t.line,
                          k == 0   ? "vertex"
                          : k == 1 ? "face"
                                   : "edge",
                          quote(&t, q));
    count[k] = (unsigned long long)v;
  }
  unsigned long long nv = count[0], nf = count[1];
  size_t count_line = t.line;
  if (nv > s->max_elements || nf > s->max_elements)
    return gf_error_set(s->err, GF_ERR_LIMIT,
                        "%s: line %zu: %llu vertices and %llu faces exceed the limit of %zu",
                        s->name, count_line, nv, nf, s->max_elements);
  /* "x y z\n" is 6 bytes at least, "3 a b c\n" 8. */
  uint64_t rest = (uint64_t)(lx.end - lx.p);
  if (6 * (uint64_t)nv + 8 * (uint64_t)nf > rest + 2)
    return gf_error_set(s->err, GF_ERR_FORMAT,
                        "%s: line %zu: %llu vertices and %llu faces cannot fit in the %llu bytes "
                        "that follow",
                        s->name, count_line, nv, nf, (unsigned long long)rest);
  if (nv == 0)
    return gf_error_set(s->err, GF_ERR_FORMAT, "%s: the OFF file holds no vertices", s->name);
  if ((st = no_nul(s, "OFF")))
    return st;
  lex_skip_line(&lx);

  char head[96];
  int hn = snprintf(head, sizeof head, "OFF\n%llu %llu 0\n", nv, nf);
  if (!put(&out, head, (size_t)hn))
    goto oom;
  for (unsigned long long i = 0; i < nv; i++) {
    double xyz[3];
    for (int k = 0; k < 3; k++) {
      if (!lex_next(&lx, &t))
        FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends in vertex %llu of %llu", s->name, lx.line,
             i, nv);
      float f;
      int kind = parse_real(t.p, t.n, &xyz[k], &f);
      if (kind == NUM_BAD)
        FAIL(GF_ERR_FORMAT, "%s: line %zu: coordinate %s of vertex %llu is not a number", s->name,
             t.line, quote(&t, q), i);
      if (kind == NUM_NONFINITE) {
        if ((st = add_patch(s, (size_t)i, k, f)))
          goto done;
        if (!put(&out, "0", 1))
          goto oom;
      } else if (!put(&out, t.p, t.n)) {
        goto oom;
      }
      if (!put(&out, k < 2 ? " " : "\n", 1))
        goto oom;
    }
    if ((st = add_pos(s, xyz)))
      goto done;
    /* Normals, colours and texture coordinates follow on the same line;
     * OpenMesh reads OFF header flags only from files it opens itself, so
     * they are not passed on. */
    (void)normals, (void)st_uv;
    lex_skip_line(&lx);
  }
  for (unsigned long long i = 0; i < nf; i++) {
    if (!lex_next(&lx, &t))
      FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends before face %llu of %llu", s->name, lx.line,
           i, nf);
    int ok;
    long long n = parse_int(t.p, t.n, &ok);
    if (!ok || n < 3)
      FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu has %s vertices, it needs 3 or more", s->name,
           t.line, i, quote(&t, q));
    if ((uint64_t)n > (uint64_t)(lx.end - lx.p))
      FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu claims %lld vertices", s->name, t.line, i, n);
    if (s->triangles + (size_t)(n - 2) > s->max_elements)
      FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu faces", s->name, t.line, s->max_elements);
    if (!put(&out, t.p, t.n))
      goto oom;
    for (long long c = 0; c < n; c++) {
      if (!lex_next(&lx, &t))
        FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends in face %llu", s->name, lx.line, i);
      long long v = parse_int(t.p, t.n, &ok);
      if (!ok)
        FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu: vertex index %s is not an integer", s->name,
             t.line, i, quote(&t, q));
      if (v < 0 || (unsigned long long)v >= nv)
        FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu names vertex %lld of %llu", s->name, t.line, i,
             v, nv);
      if (!put(&out, " ", 1) || !put(&out, t.p, t.n))
        goto oom;
    }
    if (!put(&out, "\n", 1))
      goto oom;
    s->triangles += (size_t)(n - 2);
    lex_skip_line(&lx); /* face colours */
  }
  s->vertices = (size_t)nv;
  s->input = (char *)out.p;
  s->input_size = out.n;
  return GF_OK;
oom:
  st = nomem(s);
done:
  free(out.p);
  return st;
}

/* ---- STL --------------------------------------------------------------- */

static int stl_word(const token *t, const char *w) {
  size_t n = strlen(w);
  if (t->n != n)
    return 0;
  for (size_t i = 0; i < n; i++)
    if (tolower((unsigned char)t->p[i]) != w[i])
      return 0;
  return 1;
}

/* ASCII STL, line by line: solid / facet normal / outer loop / 3 vertex /
 * endloop / endfacet / endsolid, converted to binary STL. */
static gf_status scan_stl_ascii(scan *s) {
  gf_status st = no_nul(s, "STL");
  if (st)
    return st;
  bytes out = {0};
  char q[40];
  unsigned char zero[84] = {0};
  if (!put(&out, zero, 84))
    return nomem(s);
  const char *p = s->data, *end = s->data + s->size;
  size_t line = 0, facets = 0;
  /* States: 0 outside a solid, 1 in a solid, 2 after facet, 3 in the loop
   * (k vertices read), 4 after endloop. */
  int state = 0, k = 0;
  float tri[12];
  while (p < end) {
    line++;
    const char *eol = memchr(p, '\n', (size_t)(end - p));
    if (!eol)
      eol = end;
    lexer lx = {s->data, p, eol, line, 0};
    p = eol < end ? eol + 1 : end;
    token w, t[4];
    if (!lex_next(&lx, &w))
      continue;
    int nt = 0;
    while (nt < 4 && lex_next(&lx, &t[nt]))
      nt++;
    if (state == 0) {
      if (!stl_word(&w, "solid"))
        FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'solid', found %s", s->name, line,
             quote(&w, q));
      state = 1;
    } else if (state == 1) {
      if (stl_word(&w, "endsolid")) {
        state = 0;
      } else if (stl_word(&w, "facet")) {
        if (nt != 4 || !stl_word(&t[0], "normal"))
          FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'facet normal nx ny nz'", s->name, line);
        for (int c = 0; c < 3; c++) {
          if (parse_real(t[1 + c].p, t[1 + c].n, NULL, &tri[c]) == NUM_BAD)
            FAIL(GF_ERR_FORMAT, "%s: line %zu: normal %s is not a number", s->name, line,
                 quote(&t[1 + c], q));
        }
        if (facets >= s->max_elements)
          FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu faces", s->name, line, s->max_elements);
        state = 2;
      } else {
        FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'facet' or 'endsolid', found %s", s->name, line,
             quote(&w, q));
      }
    } else if (state == 2) {
      if (!stl_word(&w, "outer") || nt != 1 || !stl_word(&t[0], "loop"))
        FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'outer loop'", s->name, line);
      state = 3, k = 0;
    } else if (state == 3 && k < 3) {
      if (!stl_word(&w, "vertex") || nt != 3)
        FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'vertex x y z', found %s", s->name, line,
             quote(&w, q));
      for (int c = 0; c < 3; c++) {
        float *f = &tri[3 + 3 * k + c];
        int kind = parse_real(t[c].p, t[c].n, NULL, f);
        if (kind == NUM_BAD)
          FAIL(GF_ERR_FORMAT, "%s: line %zu: coordinate %s is not a number", s->name, line,
               quote(&t[c], q));
        if (kind == NUM_NONFINITE)
          FAIL(GF_ERR_FORMAT,
               "%s: line %zu: non-finite coordinate %s (STL vertices are welded by position, "
               "which NaN and infinity do not allow)",
               s->name, line, quote(&t[c], q));
      }
      k++;
    } else if (state == 3) {
      if (!stl_word(&w, "endloop"))
        FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'endloop' after 3 vertices", s->name, line);
      state = 4;
    } else {
      if (!stl_word(&w, "endfacet"))
        FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'endfacet'", s->name, line);
      for (int c = 0; c < 12; c++)
        if (!put_f32(&out, tri[c]))
          goto oom;
      if (!put(&out, zero, 2))
        goto oom;
      facets++;
      state = 1;
    }
  }
  if (state != 0)
    FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends inside a %s", s->name, line,
         state == 1 ? "solid" : "facet");
  if (facets == 0)
    FAIL(GF_ERR_FORMAT, "%s: the STL file holds no triangles", s->name);
  out.p[80] = (unsigned char)facets, out.p[81] = (unsigned char)(facets >> 8);
  out.p[82] = (unsigned char)(facets >> 16), out.p[83] = (unsigned char)(facets >> 24);
  s->triangles = facets;
  s->input = (char *)out.p;
  s->input_size = out.n;
  return GF_OK;
oom:
  st = nomem(s);
done:
  free(out.p);
  return st;
}

static gf_status scan_stl(scan *s) {
  const unsigned char *d = (const unsigned char *)s->data;
  if (s->size >= 84) {
    uint64_t n =
        (uint64_t)d[80] | (uint64_t)d[81] << 8 | (uint64_t)d[82] << 16 | (uint64_t)d[83] << 24;
    if (84 + 50 * n == (uint64_t)s->size) {
      if (n == 0)
        return gf_error_set(s->err, GF_ERR_FORMAT, "%s: the STL file holds no triangles", s->name);
      if (n > s->max_elements)
        return gf_error_set(s->err, GF_ERR_LIMIT,
                            "%s: byte 80: %llu triangles exceed the limit of %zu", s->name,
                            (unsigned long long)n, s->max_elements);
      for (uint64_t t = 0; t < n; t++)
        for (int c = 3; c < 12; c++) {
          size_t at = 84 + 50 * (size_t)t + 4 * (size_t)c;
          uint32_t u = (uint32_t)d[at] | (uint32_t)d[at + 1] << 8 | (uint32_t)d[at + 2] << 16 |
                       (uint32_t)d[at + 3] << 24;
          float f;
          memcpy(&f, &u, 4);
          if (!isfinite(f))
            return gf_error_set(s->err, GF_ERR_FORMAT,
                                "%s: byte %zu: triangle %llu has a non-finite coordinate (STL "
                                "vertices are welded by position, which NaN does not allow)",
                                s->name, at, (unsigned long long)t);
        }
      s->triangles = (size_t)n;
      return GF_OK; /* OpenMesh reads the caller's bytes */
    }
  }
  const char *p = s->data, *end = s->data + s->size;
  while (p < end && is_ws((unsigned char)*p))
    p++;
  if (starts_with(p, end, "solid"))
    return scan_stl_ascii(s);
  if (s->size >= 84) {
    uint64_t n =
        (uint64_t)d[80] | (uint64_t)d[81] << 8 | (uint64_t)d[82] << 16 | (uint64_t)d[83] << 24;
    return gf_error_set(
        s->err, GF_ERR_FORMAT,
        "%s: byte 80: binary STL of %llu triangles must be %llu bytes, the file has "
        "%zu",
        s->name, (unsigned long long)n, (unsigned long long)(84 + 50 * n), s->size);
  }
  return gf_error_set(s->err, GF_ERR_FORMAT,
                      "%s: byte 0: neither binary STL (84 bytes at least) nor ASCII ('solid')",
                      s->name);
}
#undef FAIL

/* ---- Reading ----------------------------------------------------------- */

/* OBJ: puts the faces OpenMesh was not shown back where they were. */
static gf_status obj_merge(scan *s, gf_mesh *m) {
  if (!s->repeat_count)
    return GF_OK;
  size_t total = m->face_count + s->repeat_tri_count;
  uint32_t *faces = malloc(3 * total * sizeof *faces + 1);
  if (!faces)
    return nomem(s);
  size_t src = 0, dst = 0, rt = 0;
  for (size_t r = 0; r < s->repeat_count; r++) {
    size_t n = s->repeats[r].at - src;
    memcpy(faces + 3 * dst, m->faces + 3 * src, 3 * n * sizeof *faces);
    src += n, dst += n;
    memcpy(faces + 3 * dst, s->repeat_tris + 3 * rt, 3 * s->repeats[r].len * sizeof *faces);
    dst += s->repeats[r].len, rt += s->repeats[r].len;
  }
  memcpy(faces + 3 * dst, m->faces + 3 * src, 3 * (m->face_count - src) * sizeof *faces);
  free(m->faces);
  m->faces = faces;
  m->face_count = total;
  return GF_OK;
}

/* `dir`: the folder a .gltf's relative URIs resolve in, or NULL for none. */
static gf_status read_memory(const void *data, size_t size, const char *name,
                             const gf_mesh_read_options *options, const char *dir, gf_mesh **out,
                             gf_error *err) {
  *out = NULL;
  if (!name)
    name = "mesh";
  if (!data && size)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: no data", name);
  gf_mesh_read_options o = {0};
  if (options)
    o = *options;
  size_t max_elements = GF_MESH_MAX_ELEMENTS;
  if (o.max_elements && o.max_elements < max_elements)
    max_elements = o.max_elements;
  size_t max_bytes = o.max_bytes ? o.max_bytes : (size_t)4 << 30;
  if (size > max_bytes)
    return gf_error_set(err, GF_ERR_LIMIT, "%s: %zu bytes exceed the limit of %zu", name, size,
                        max_bytes);
  gf_mesh_format format = o.format;
  if (format == GF_MESH_FORMAT_AUTO)
    format = gf_mesh_format_sniff(data, size);
  if (format == GF_MESH_FORMAT_AUTO)
    return gf_error_set(err, GF_ERR_FORMAT,
                        size ? "%s: not a mesh file (OBJ, PLY, OFF, STL, Draco or glTF)"
                             : "%s: an empty file, not a mesh",
                        name);
  if (format == GF_MESH_FORMAT_DRACO) {
    if (size < 5 || memcmp(data, "DRACO", 5) != 0)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: byte 0: not a Draco file (no 'DRACO' magic)",
                          name);
    return gf__draco_read(data, size, name, max_elements, out, err);
  }
  if (format == GF_MESH_FORMAT_GLTF)
    return gf__gltf_read(data, size, name, dir, &o, max_elements, out, err);
  if (format < GF_MESH_FORMAT_OBJ || format > GF_MESH_FORMAT_DRACO)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: unknown mesh format %d", name, (int)format);

  scan s = {0};
  s.name = name;
  s.data = size ? data : "";
  s.size = size;
  s.max_elements = max_elements;
  s.err = err;
  gf_status st;
  switch (format) {
  case GF_MESH_FORMAT_OBJ: st = scan_obj(&s); break;
  case GF_MESH_FORMAT_PLY: st = scan_ply(&s); break;
  case GF_MESH_FORMAT_OFF: st = scan_off(&s); break;
  default: st = scan_stl(&s); break;
  }
  if (st) {
    scan_free(&s);
    return st;
  }
  gf_mesh *m = NULL;
  st = gf__openmesh_read(s.input ? s.input : s.data, s.input ? s.input_size : s.size, format, name,
                         max_elements, &m, err);
  if (st) {
    scan_free(&s);
    return st;
  }
  /* The scan saw every vertex and face; OpenMesh must agree (STL welds
   * vertices and drops triangles whose corners weld together). */
  int agree = format == GF_MESH_FORMAT_STL
                  ? m->face_count <= s.triangles
                  : m->vertex_count == s.vertices && m->face_count == s.triangles;
  if (!agree) {
    st = gf_error_set(err, GF_ERR_INTERNAL,
                      "%s: OpenMesh read %zu vertices and %zu faces where %zu and %zu were "
                      "expected",
                      name, m->vertex_count, m->face_count, s.vertices, s.triangles);
    gf_mesh_free(m);
    scan_free(&s);
    return st;
  }
  for (size_t i = 0; i < s.patch_count; i++)
    m->positions[3 * s.patches[i].vertex + (size_t)s.patches[i].component] = s.patches[i].value;
  if (s.pos && s.pos_count == m->vertex_count) {
    /* The scan's binary64 positions replace OpenMesh's float32 ones (and
     * the patches). Both list the vertices in file order: every finite
     * coordinate OpenMesh read must be the float32 rounding of the scan's
     * (one float step apart at most, where rounding the decimal to double
     * first rounds the other way), or the orders differ. */
    for (size_t i = 0; i < 3 * s.pos_count; i++) {
      double d = s.pos[i], f = m->positions[i];
      float r = (float)d;
      if (isfinite(d) && isfinite(f) && isfinite(r) && f != r && f != nextafterf(r, INFINITY) &&
          f != nextafterf(r, -INFINITY)) {
        st = gf_error_set(err, GF_ERR_INTERNAL,
                          "%s: vertex %zu: OpenMesh read coordinate %.9g where the file holds "
                          "%.17g: the vertex orders differ",
                          name, i / 3, f, d);
        gf_mesh_free(m);
        scan_free(&s);
        return st;
      }
    }
    memcpy(m->positions, s.pos, 3 * s.pos_count * sizeof(double));
  }
  if (format == GF_MESH_FORMAT_OBJ) {
    /* OpenMesh indexes OBJ colours by vertex only when every v line has one. */
    if (m->colors && s.obj_colored_lines != s.vertices) {
      free(m->colors);
      m->colors = NULL;
    }
    st = obj_merge(&s, m);
  }
  scan_free(&s);
  if (st) {
    gf_mesh_free(m);
    return st;
  }
  *out = m;
  return GF_OK;
}

gf_status gf_mesh_read_memory(const void *data, size_t size, const char *name,
                              const gf_mesh_read_options *options, gf_mesh **out, gf_error *err) {
  return read_memory(data, size, name, options, NULL, out, err);
}

gf_status gf_mesh_read(const char *path, const gf_mesh_read_options *options, gf_mesh **out,
                       gf_error *err) {
  *out = NULL;
  if (!path)
    return gf_error_set(err, GF_ERR_ARGUMENT, "no input path");
  void *data = NULL;
  size_t size = 0;
  gf_status st = gf_read_file(path, options ? options->max_bytes : 0, &data, &size, err);
  if (st)
    return st;
  const char *name = strcmp(path, "-") == 0 ? "standard input" : path;
  /* A .gltf's external files resolve in its own folder. */
  char *dir = NULL;
  if (strcmp(path, "-") != 0) {
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) : 1;
    dir = malloc(n + 2);
    if (!dir) {
      gf_free(data);
      return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", path);
    }
    if (!slash)
      strcpy(dir, ".");
    else if (n == 0)
      strcpy(dir, "/");
    else {
      memcpy(dir, path, n);
      dir[n] = 0;
    }
  }
  st = read_memory(data, size, name, options, dir, out, err);
  free(dir);
  gf_free(data);
  return st;
}
