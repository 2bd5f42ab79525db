/* The OBJ scanner (mesh_scan.h) and the merge of the faces it kept back. */
#include <stdlib.h>
#include <string.h>

#include "mesh_scan.h"

/* What obj_corner found. */
enum { CORNER_OK, CORNER_MALFORMED, CORNER_ZERO /* index 0: OBJ counts from 1 */ };

/* One corner of an OBJ face: "v", "v/vt", "v//vn" or "v/vt/vn". */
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
      idx[k] = scan_parse_int(p, (size_t)(q - p), &ok);
      if (!ok)
        return CORNER_MALFORMED;
      if (idx[k] == 0)
        return CORNER_ZERO;
      has[k] = 1;
    } else if (k == 0) {
      return CORNER_MALFORMED;
    }
    if (q == end)
      return CORNER_OK;
    p = q + 1;
    if (k == 2)
      return CORNER_MALFORMED; /* a fourth component */
  }
  return CORNER_OK;
}

/* Resolves an OBJ index (1-based, or negative from the last element so far). */
static long long obj_resolve(long long i, size_t so_far) {
  return i > 0 ? i - 1 : (long long)so_far + i;
}

static gf_status obj_add_repeat(scan *s, const uint32_t *corners, size_t n) {
  size_t t = n - 2;
  if (gf_array_grow((void **)&s->repeats, &s->repeat_cap, s->repeat_count + 1,
                    sizeof *s->repeats) ||
      gf_array_grow((void **)&s->repeat_tris, &s->repeat_tri_cap, 3 * (s->repeat_tri_count + t),
                    sizeof *s->repeat_tris))
    return scan_nomem(s);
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

gf_status scan_obj(scan *s) {
  gf_status st = scan_no_nul(s, "OBJ");
  if (st)
    return st;
  s->input = malloc(s->size + 1);
  if (!s->input)
    return scan_nomem(s);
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
  while (p < end) {
    lexer lx = scan_line(s, &p, ++line);
    const char *eol = lx.end;
    token tok[8], kw;
    if (!scan_lex(&lx, &kw) || kw.p[0] == '#')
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
      while (nt < 8 && scan_lex(&lx, &tok[nt]))
        nt++;
      if (nt < 3)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: a vertex needs 3 coordinates, this one has %d",
                  s->name, line, nt);
      if (nv >= s->max_elements)
        SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu vertices", s->name, line,
                  s->max_elements);
      double xyz[3];
      for (int k = 0; k < 3; k++) {
        float f;
        int kind = scan_parse_real(tok[k].p, tok[k].n, &xyz[k], &f);
        if (kind == NUM_BAD)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: coordinate %s is not a number", s->name, line,
                    scan_quote(&tok[k], q));
        if (kind == NUM_NONFINITE) {
          if ((st = scan_add_patch(s, nv, k, f)))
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
          if (scan_parse_real(tok[k].p, tok[k].n, NULL, &f) != NUM_FINITE)
            SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: vertex colour %s is not a finite number",
                      s->name, line, scan_quote(&tok[k], q));
        }
        s->obj_colored_lines++;
      }
      if ((st = scan_add_pos(s, xyz)))
        goto done;
      nv++;
    } else if (KW("vt") || KW("vn")) {
      int need = KW("vt") ? 2 : 3, nt = 0;
      while (nt < need && scan_lex(&lx, &tok[nt]))
        nt++;
      if (nt < need)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: '%.*s' needs %d values, this one has %d", s->name,
                  line, (int)kw.n, kw.p, need, nt);
      for (int k = 0; k < need; k++) {
        float f;
        int kind = scan_parse_real(tok[k].p, tok[k].n, NULL, &f);
        if (kind != NUM_FINITE)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: %s value %s is not a finite number", s->name,
                    line, need == 2 ? "texture coordinate" : "normal", scan_quote(&tok[k], q));
      }
      if (need == 2) {
        if (++nvt > s->max_elements)
          SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu texture coordinates", s->name, line,
                    s->max_elements);
      } else if (++nvn > s->max_elements) {
        SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu normals", s->name, line,
                  s->max_elements);
      }
    } else if (KW("f")) {
      size_t n = 0;
      token t;
      while (scan_lex(&lx, &t)) {
        long long idx[3];
        int has[3];
        int corner = obj_corner(&t, idx, has);
        if (corner == CORNER_ZERO)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face corner %s holds index 0 (OBJ counts from 1)",
                    s->name, line, scan_quote(&t, q));
        if (corner == CORNER_MALFORMED)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face corner %s is not v, v/vt, v//vn or v/vt/vn",
                    s->name, line, scan_quote(&t, q));
        long long v = obj_resolve(idx[0], nv);
        if (v < 0)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld names no vertex (%zu so far)",
                    s->name, line, idx[0], nv);
        if (idx[0] > max_v)
          max_v = idx[0], max_v_line = line;
        if (has[1]) {
          if (obj_resolve(idx[1], nvt) < 0)
            SCAN_FAIL(GF_ERR_FORMAT,
                      "%s: line %zu: texture index %lld names no texture coordinate (%zu so far)",
                      s->name, line, idx[1], nvt);
          if (idx[1] > max_vt)
            max_vt = idx[1], max_vt_line = line;
        }
        if (has[2]) {
          if (obj_resolve(idx[2], nvn) < 0)
            SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: normal index %lld names no normal (%zu so far)",
                      s->name, line, idx[2], nvn);
          if (idx[2] > max_vn)
            max_vn = idx[2], max_vn_line = line;
        }
        if (v >= (long long)s->max_elements)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld is beyond any vertex", s->name,
                    line, idx[0]);
        if (gf_array_grow((void **)&corners, &corner_cap, n + 1, sizeof *corners)) {
          st = scan_nomem(s);
          goto done;
        }
        corners[n++] = (uint32_t)v;
      }
      if (n < 3)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: a face needs at least 3 vertices, this one has %zu",
                  s->name, line, n);
      if (s->triangles + s->repeat_tri_count + (n - 2) > s->max_elements)
        SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu faces", s->name, line,
                  s->max_elements);
      if (gf_array_grow((void **)&tmp, &tmp_cap, n, sizeof *tmp)) {
        st = scan_nomem(s);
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
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld names no vertex (%zu in the file)",
              s->name, max_v_line, max_v, nv);
  if (max_vt > (long long)nvt)
    SCAN_FAIL(GF_ERR_FORMAT,
              "%s: line %zu: texture index %lld names no texture coordinate (%zu in the file)",
              s->name, max_vt_line, max_vt, nvt);
  if (max_vn > (long long)nvn)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: normal index %lld names no normal (%zu in the file)",
              s->name, max_vn_line, max_vn, nvn);
  if (nv == 0)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: no vertices: not an OBJ mesh", s->name);
  s->vertices = nv;
  st = GF_OK;
done:
  free(corners);
  free(tmp);
  return st;
}

/* OBJ: puts the faces OpenMesh was not shown back where they were. */
gf_status scan_obj_merge(scan *s, gf_mesh *m) {
  if (!s->repeat_count)
    return GF_OK;
  size_t total = m->face_count + s->repeat_tri_count;
  uint32_t *faces = malloc(3 * total * sizeof *faces + 1);
  if (!faces)
    return scan_nomem(s);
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
