/* The mesh stage's scanners (mesh_scan.c, mesh_read_{obj,ply,off,stl}.c):
 * the state one strict pass over an untrusted OBJ, PLY, OFF or STL file
 * fills, the lexer and number parsers they share, and the canonical input
 * each hands OpenMesh (mesh_read.c explains the whole read). Internal to
 * libgf/src/mesh/. */
#ifndef GF_MESH_SCAN_H
#define GF_MESH_SCAN_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "common/array.h"
#include "gf/mesh.h"

/* ---- Characters and keywords (mesh_format.c) ---------------------------- */

static inline int is_space(int c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
static inline int is_ws(int c) {
  return is_space(c) || c == '\n';
}

static inline int starts_with(const char *p, const char *end, const char *s) {
  size_t n = strlen(s);
  return (size_t)(end - p) >= n && memcmp(p, s, n) == 0;
}

/* The triangle count of a binary STL (bytes 80-83, little-endian): the file
 * is binary STL exactly when it is 84 + 50 * count bytes long. */
static inline uint64_t mesh_stl_count(const unsigned char *d) {
  return (uint64_t)d[80] | (uint64_t)d[81] << 8 | (uint64_t)d[82] << 16 | (uint64_t)d[83] << 24;
}

/* ASCII case-insensitive equality of two NUL-terminated strings. */
int mesh_name_is(const char *a, const char *b);

/* The header keyword of OFF and its variants: [ST][C][N][4][n]OFF. Returns
 * its length when `p` starts with one followed by white space or the end. */
size_t mesh_off_keyword(const char *p, const char *end);

/* ---- The scan state ------------------------------------------------------ */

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
  /* Direct reads (OBJ, PLY): the scan builds the mesh itself, as OpenMesh's
   * read of the canonical input would (mesh_read.c); `reference` asks for
   * the canonical input and OpenMesh's read instead (the readers' oracle in
   * tests/test_mesh_direct.c). */
  int reference;
  gf_mesh *mesh;
  /* OBJ, direct: what OpenMesh's second pass sees, kept until the end
   * (indices may point forward): vt, vn and v-line colours as OpenMesh
   * stores them (float), and every corner of the faces it is shown as
   * (v, vt, vn) with PM-style UINT32_MAX for a missing index. */
  float *obj_vt, *obj_vn, *obj_vc;
  size_t obj_vt_cap, obj_vn_cap, obj_vc_cap, obj_vn_count;
  uint32_t *obj_corners;
  size_t obj_corner_count, obj_corner_cap;
  size_t obj_faces_shown; /* faces OpenMesh would be shown (no repeats) */
  uint32_t *tris;         /* direct: every face's fan, in file order */
  size_t tri_count, tri_cap;
} scan;

void scan_free(scan *s);
gf_status scan_nomem(scan *s);
gf_status scan_add_pos(scan *s, const double p[3]);
gf_status scan_add_patch(scan *s, size_t vertex, int component, double value);

/* Sets st to the error and jumps to the scanner's `done:` cleanup. */
#define SCAN_FAIL(status, ...)                                                                     \
  do {                                                                                             \
    st = gf_error_set(s->err, status, __VA_ARGS__);                                                \
    goto done;                                                                                     \
  } while (0)

/* ---- Numbers ------------------------------------------------------------- */

/* Numbers as libstdc++'s `>> float` reads them, which is what OpenMesh's text
 * readers use. A token is a number only when all of it is one; `nan`, `inf`
 * and `infinity` (any case, signed) and decimals beyond float's range are
 * NUM_NONFINITE: iostreams fail on them, so they are patched in afterwards. */
enum { NUM_BAD, NUM_FINITE, NUM_NONFINITE };

/* *f gets the float iostreams would read; *d, when d is not NULL, the
 * double (strtod's: finite for a decimal beyond float's range but within
 * double's; for nan and inf the float's value). */
int scan_parse_real(const char *s, size_t n, double *d, float *f);

/* A decimal integer, optionally signed; *ok = 0 when it is not one or its
 * magnitude exceeds 2^62 (no count or index gets near that). */
long long scan_parse_int(const char *s, size_t n, int *ok);

/* ---- Tokens -------------------------------------------------------------- */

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
int scan_lex(lexer *lx, token *t);
/* Skips to the start of the next line. */
void scan_skip_line(lexer *lx);
/* A token quoted for a message: at most 24 characters. */
const char *scan_quote(const token *t, char buf[40]);
/* GF_ERR_FORMAT naming the first NUL byte of a text `label` file. */
gf_status scan_no_nul(scan *s, const char *label);

/* Line `line` of the scanned text, from *p to its '\n' (or the end), as a
 * lexer over it; *p moves to the start of the next line. */
static inline lexer scan_line(const scan *s, const char **p, size_t line) {
  const char *end = s->data + s->size;
  const char *eol = memchr(*p, '\n', (size_t)(end - *p));
  if (!eol)
    eol = end;
  lexer lx = {s->data, *p, eol, line, 0};
  *p = eol < end ? eol + 1 : end;
  return lx;
}

/* ---- The canonical inputs ------------------------------------------------ */

/* A growable byte buffer for the canonical inputs. */
typedef struct bytes {
  unsigned char *p;
  size_t n, cap;
} bytes;

/* Appends n bytes, keeping a NUL after them; GF_ERR_NOMEM (no message)
 * when the buffer cannot grow. */
static inline gf_status put(bytes *b, const void *src, size_t n) {
  if (b->n + n + 1 > b->cap && gf_array_grow((void **)&b->p, &b->cap, b->n + n + 1, 1))
    return GF_ERR_NOMEM;
  memcpy(b->p + b->n, src, n);
  b->n += n;
  b->p[b->n] = 0;
  return GF_OK;
}

static inline gf_status put_u32(bytes *b, uint32_t v) {
  unsigned char c[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                        (unsigned char)(v >> 24)};
  return put(b, c, 4);
}

static inline gf_status put_f32(bytes *b, float f) {
  uint32_t u;
  memcpy(&u, &f, 4);
  return put_u32(b, u);
}

/* Hands the canonical input to the scan (out no longer owns it). */
static inline void scan_take(scan *s, bytes *out) {
  s->input = (char *)out->p;
  s->input_size = out->n;
  out->p = NULL;
}

/* Sets st to out of memory and jumps to the scanner's `done:` cleanup. */
#define SCAN_NOMEM()                                                                               \
  do {                                                                                             \
    st = scan_nomem(s);                                                                            \
    goto done;                                                                                     \
  } while (0)

/* ---- The scanners: each checks the whole file and fills s ---------------- */

gf_status scan_obj(scan *s);
gf_status scan_ply(scan *s);
gf_status scan_off(scan *s);
gf_status scan_stl(scan *s);
/* OBJ: puts the faces OpenMesh was not shown back where they were. */
gf_status scan_obj_merge(scan *s, gf_mesh *m);
/* OBJ, direct: the mesh from what scan_obj kept (s->mesh). */
gf_status scan_obj_build(scan *s);

/* Appends one triangle to s->tris. */
static inline gf_status scan_add_tri(scan *s, uint32_t a, uint32_t b, uint32_t c) {
  if (s->tri_count + 1 > s->tri_cap &&
      gf_array_grow((void **)&s->tris, &s->tri_cap, s->tri_count + 1, 3 * sizeof(uint32_t)))
    return scan_nomem(s);
  uint32_t *t = s->tris + 3 * s->tri_count++;
  t[0] = a, t[1] = b, t[2] = c;
  return GF_OK;
}

/* Moves s->tris into m (made with no faces). */
static inline void scan_give_tris(scan *s, gf_mesh *m) {
  if (!s->tris)
    return;
  free(m->faces);
  m->faces = s->tris;
  m->face_count = s->tri_count;
  s->tris = NULL;
}

/* OBJ, PLY, OFF, STL after the format is known (mesh_read.c): the strict
 * scan, then the mesh built by the scan itself (OBJ, PLY) or OpenMesh's read
 * of the canonical input (OFF, STL, and every format when `reference`). */
gf_status mesh_read_scanned(const void *data, size_t size, const char *name,
                            gf_mesh_format format, size_t max_elements, int reference,
                            gf_mesh **out, gf_error *err);

#endif
