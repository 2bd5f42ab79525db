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

/* OBJ's vt, vn and colour values as OpenMesh stores them: OpenMesh 9 reads
 * them with `>> float` (strtof's rounding, not the float nearest strtod's
 * double: tests/test_mesh_direct.c holds a number where the two differ). */
#define OBJ_FLOAT(d, f) ((void)(d), (f))

/* Stores k floats as entry i of a growing array (3 floats an entry). */
static gf_status obj_push3(scan *s, float **a, size_t *cap, size_t i, const float *v, int k) {
  if (gf_array_grow((void **)a, cap, i + 1, 3 * sizeof **a))
    return scan_nomem(s);
  memcpy(*a + 3 * i, v, (size_t)k * sizeof **a);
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

/* What the OBJ scan carries from line to line. */
typedef struct {
  int direct; /* the mesh is built here (not a reference read through OpenMesh) */
  size_t nv, nvt, nvn;
  /* Forward references are legal (OpenMesh reads every v before any f), so
   * the largest positive index is checked at the end. */
  long long max_v, max_vt, max_vn;
  size_t max_v_line, max_vt_line, max_vn_line;
  uint32_t *corners, *tmp;
  size_t corner_cap, tmp_cap;
  char q[40];
} obj_state;

/* "v x y z [r g b]". */
static gf_status obj_vertex_line(scan *s, obj_state *o, lexer *lx, size_t line) {
  gf_status st;
  token tok[8];
  int nt = 0;
  while (nt < 8 && scan_lex(lx, &tok[nt]))
    nt++;
  if (nt < 3)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: a vertex needs 3 coordinates, this one has %d", s->name,
              line, nt);
  if (o->nv >= s->max_elements)
    SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu vertices", s->name, line, s->max_elements);
  double xyz[3];
  for (int k = 0; k < 3; k++) {
    float f;
    int kind = scan_parse_real(tok[k].p, tok[k].n, &xyz[k], &f);
    if (kind == NUM_BAD)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: coordinate %s is not a number", s->name, line,
                scan_quote(&tok[k], o->q));
    if (kind == NUM_NONFINITE && !o->direct) {
      if ((st = scan_add_patch(s, o->nv, k, f)))
        goto done;
      char *c = s->input + (tok[k].p - s->data);
      memset(c, ' ', tok[k].n);
      c[0] = '0';
    }
  }
  /* OpenMesh takes tokens 4-6 as a colour when all three parse. */
  if (nt >= 6) {
    float rgb[3];
    for (int k = 3; k < 6; k++) {
      float f;
      double d;
      if (scan_parse_real(tok[k].p, tok[k].n, &d, &f) != NUM_FINITE)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: vertex colour %s is not a finite number", s->name,
                  line, scan_quote(&tok[k], o->q));
      rgb[k - 3] = OBJ_FLOAT(d, f);
    }
    if (o->direct && (st = obj_push3(s, &s->obj_vc, &s->obj_vc_cap, s->obj_colored_lines, rgb, 3)))
      goto done;
    s->obj_colored_lines++;
  }
  if ((st = scan_add_pos(s, xyz)))
    goto done;
  o->nv++;
  st = GF_OK;
done:
  return st;
}

/* "vt u v" (need = 2) or "vn x y z" (need = 3). */
static gf_status obj_attr_line(scan *s, obj_state *o, lexer *lx, size_t line, int need) {
  gf_status st;
  token tok[3];
  int nt = 0;
  while (nt < need && scan_lex(lx, &tok[nt]))
    nt++;
  if (nt < need)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: '%s' needs %d values, this one has %d", s->name, line,
              need == 2 ? "vt" : "vn", need, nt);
  float val[3];
  for (int k = 0; k < need; k++) {
    float f;
    double d;
    int kind = scan_parse_real(tok[k].p, tok[k].n, &d, &f);
    if (kind != NUM_FINITE)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: %s value %s is not a finite number", s->name, line,
                need == 2 ? "texture coordinate" : "normal", scan_quote(&tok[k], o->q));
    val[k] = OBJ_FLOAT(d, f);
  }
  if (o->direct && (st = need == 2 ? obj_push3(s, &s->obj_vt, &s->obj_vt_cap, o->nvt, val, 2)
                                   : obj_push3(s, &s->obj_vn, &s->obj_vn_cap, o->nvn, val, 3)))
    goto done;
  if (need == 2) {
    if (++o->nvt > s->max_elements)
      SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu texture coordinates", s->name, line,
                s->max_elements);
  } else if (++o->nvn > s->max_elements) {
    SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu normals", s->name, line, s->max_elements);
  }
  st = GF_OK;
done:
  return st;
}

/* "f c c c ...": a fan of triangles; copy_kw is the keyword in OpenMesh's copy. */
static gf_status obj_face_line(scan *s, obj_state *o, lexer *lx, size_t line, char *copy_kw) {
  gf_status st;
  size_t n = 0, corner0 = s->obj_corner_count;
  token t;
  while (scan_lex(lx, &t)) {
    long long idx[3];
    int has[3];
    int corner = obj_corner(&t, idx, has);
    if (corner == CORNER_ZERO)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face corner %s holds index 0 (OBJ counts from 1)",
                s->name, line, scan_quote(&t, o->q));
    if (corner == CORNER_MALFORMED)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face corner %s is not v, v/vt, v//vn or v/vt/vn",
                s->name, line, scan_quote(&t, o->q));
    long long v = obj_resolve(idx[0], o->nv);
    if (v < 0)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld names no vertex (%zu so far)",
                s->name, line, idx[0], o->nv);
    if (idx[0] > o->max_v)
      o->max_v = idx[0], o->max_v_line = line;
    if (has[1]) {
      if (obj_resolve(idx[1], o->nvt) < 0)
        SCAN_FAIL(GF_ERR_FORMAT,
                  "%s: line %zu: texture index %lld names no texture coordinate (%zu so far)",
                  s->name, line, idx[1], o->nvt);
      if (idx[1] > o->max_vt)
        o->max_vt = idx[1], o->max_vt_line = line;
    }
    if (has[2]) {
      if (obj_resolve(idx[2], o->nvn) < 0)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: normal index %lld names no normal (%zu so far)",
                  s->name, line, idx[2], o->nvn);
      if (idx[2] > o->max_vn)
        o->max_vn = idx[2], o->max_vn_line = line;
    }
    if (v >= (long long)s->max_elements)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld is beyond any vertex", s->name, line,
                idx[0]);
    if (gf_array_grow((void **)&o->corners, &o->corner_cap, n + 1, sizeof *o->corners)) {
      st = scan_nomem(s);
      goto done;
    }
    o->corners[n++] = (uint32_t)v;
    if (o->direct && (has[1] || has[2])) {
      /* Every corner with a vt or vn as OpenMesh's second pass sees it
       * (dropped again below for a face it is not shown). */
      uint32_t c[3] = {(uint32_t)v, has[1] ? (uint32_t)obj_resolve(idx[1], o->nvt) : UINT32_MAX,
                       has[2] ? (uint32_t)obj_resolve(idx[2], o->nvn) : UINT32_MAX};
      if (gf_array_grow((void **)&s->obj_corners, &s->obj_corner_cap, s->obj_corner_count + 1,
                        3 * sizeof *s->obj_corners)) {
        st = scan_nomem(s);
        goto done;
      }
      memcpy(s->obj_corners + 3 * s->obj_corner_count++, c, sizeof c);
    }
  }
  if (n < 3)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: a face needs at least 3 vertices, this one has %zu",
              s->name, line, n);
  if (s->triangles + s->repeat_tri_count + (n - 2) > s->max_elements)
    SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu faces", s->name, line, s->max_elements);
  if (gf_array_grow((void **)&o->tmp, &o->tmp_cap, n, sizeof *o->tmp)) {
    st = scan_nomem(s);
    goto done;
  }
  if (o->direct) {
    /* Every face's fan in file order, which is where the merge puts
     * the repeating ones back; OpenMesh is not shown those, so their
     * o->corners give no attributes. */
    for (size_t k = 1; k + 1 < n; k++)
      if ((st = scan_add_tri(s, o->corners[0], o->corners[k], o->corners[k + 1])))
        goto done;
    if (has_repeat(o->corners, n, o->tmp)) {
      s->obj_corner_count = corner0;
      s->repeat_tri_count += n - 2;
      /* Where its triangles are, for the colours (scan_obj_build). */
      if (gf_array_grow((void **)&s->repeats, &s->repeat_cap, s->repeat_count + 1,
                        sizeof *s->repeats)) {
        st = scan_nomem(s);
        goto done;
      }
      s->repeats[s->repeat_count++] = (repeat){s->tri_count - (n - 2), n - 2};
    } else {
      s->triangles += n - 2;
      s->obj_faces_shown++;
    }
  } else if (has_repeat(o->corners, n, o->tmp)) {
    /* OpenMesh would drop the repeats; keep the face as stored. */
    if ((st = obj_add_repeat(s, o->corners, n)))
      goto done;
    *copy_kw = '#';
  } else {
    s->triangles += n - 2;
  }
  st = GF_OK;
done:
  return st;
}

gf_status scan_obj(scan *s) {
  gf_status st = scan_no_nul(s, "OBJ");
  if (st)
    return st;
  /* The text OpenMesh is handed (reference reads only): a copy to blank. */
  const int direct = !s->reference;
  if (direct) {
    /* Room for as many vertices and triangles as the bytes allow (a line
     * "v 0 0 0" or "f 1 2 3" is 8 of them): the arrays then never move
     * while they fill, and the pages never touched cost nothing. */
    size_t most = s->size / 8 + 1;
    if (most > s->max_elements)
      most = s->max_elements;
    /* Only a hint: where the room is refused, the arrays grow as they fill. */
    (void)gf_array_grow((void **)&s->pos, &s->pos_cap, most, 3 * sizeof(double));
    (void)gf_array_grow((void **)&s->tris, &s->tri_cap, most, 3 * sizeof(uint32_t));
  } else {
    s->input = malloc(s->size + 1);
    if (!s->input)
      return scan_nomem(s);
    memcpy(s->input, s->data, s->size);
    s->input[s->size] = 0;
    s->input_size = s->size;
  }

  obj_state o = {.direct = direct};
  const char *p = s->data, *end = s->data + s->size;
  size_t line = 0;
  while (p < end) {
    lexer lx = scan_line(s, &p, ++line);
    const char *eol = lx.end;
    token kw;
    st = GF_OK;
    if (!scan_lex(&lx, &kw) || kw.p[0] == '#')
      continue;
    /* A token starting with '#' ends the statement: blank the rest of the
     * line for OpenMesh, which would read it as data. */
    const char *hash = NULL;
    for (const char *c = kw.p + kw.n; c < eol; c++) {
      c = memchr(c, '#', (size_t)(eol - c));
      if (!c)
        break;
      if (is_space((unsigned char)c[-1])) {
        hash = c;
        break;
      }
    }
    if (hash) {
      if (!direct)
        memset(s->input + (hash - s->data), ' ', (size_t)(eol - hash));
      lx.end = hash;
    }
    char *copy_kw = direct ? NULL : s->input + (kw.p - s->data);
#define KW(str) (kw.n == sizeof str - 1 && memcmp(kw.p, str, kw.n) == 0)
    if (KW("v"))
      st = obj_vertex_line(s, &o, &lx, line);
    else if (KW("vt") || KW("vn"))
      st = obj_attr_line(s, &o, &lx, line, KW("vt") ? 2 : 3);
    else if (KW("f"))
      st = obj_face_line(s, &o, &lx, line, copy_kw);
    else if (KW("mtllib") || KW("usemtl") || KW("vc")) {
      /* OpenMesh would open the material file (any path, relative to the
       * working directory when reading from memory); gf uses no materials. */
      if (copy_kw)
        *copy_kw = '#';
    }
#undef KW
    if (st)
      goto done;
  }
  if (o.max_v > (long long)o.nv)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face index %lld names no vertex (%zu in the file)",
              s->name, o.max_v_line, o.max_v, o.nv);
  if (o.max_vt > (long long)o.nvt)
    SCAN_FAIL(GF_ERR_FORMAT,
              "%s: line %zu: texture index %lld names no texture coordinate (%zu in the file)",
              s->name, o.max_vt_line, o.max_vt, o.nvt);
  if (o.max_vn > (long long)o.nvn)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: normal index %lld names no normal (%zu in the file)",
              s->name, o.max_vn_line, o.max_vn, o.nvn);
  if (o.nv == 0)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: no vertices: not an OBJ mesh", s->name);
  s->vertices = o.nv;
  s->obj_vn_count = o.nvn;
  st = GF_OK;
done:
  free(o.corners);
  free(o.tmp);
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

/* A per-vertex attribute as the OpenMesh importer stored it
 * (mesh_io_openmesh.cpp's set_first): the first value a vertex gets is kept;
 * a later different one counts the vertex once in *conflicts. */
static void set_first(float *dst, unsigned char *set, uint32_t v, const float *val, int k,
                      size_t *conflicts) {
  float *d = dst + (size_t)k * v;
  if (!set[v]) {
    memcpy(d, val, (size_t)k * sizeof *d);
    set[v] = 1;
  } else if (set[v] == 1 && memcmp(d, val, (size_t)k * sizeof *d) != 0) {
    if (conflicts)
      (*conflicts)++;
    set[v] = 2;
  }
}

/* OBJ, direct: the mesh OpenMesh's read of the canonical text and the merge
 * of the kept-back faces gave (mesh_read.c). OpenMesh's second pass hands
 * each corner's vt, vn and v-line colour to its vertex (the first value
 * stays); a file whose faces it is not shown any of is a point cloud to it,
 * and it then gives normals and colours to all vertices in order when there
 * are as many as vertices. Colours stay only when every v line has one. */
gf_status scan_obj_build(scan *s) {
  size_t nv = s->vertices;
  const uint32_t *c = s->obj_corners;
  size_t nc = s->obj_corner_count;
  int cloud = s->obj_faces_shown == 0;
  int has_uv = 0, has_n = 0;
  for (size_t i = 0; i < nc && !(has_uv && has_n); i++) {
    has_uv |= c[3 * i + 1] != UINT32_MAX;
    has_n |= c[3 * i + 2] != UINT32_MAX;
  }
  int all_colored = s->obj_colored_lines == nv;
  if (cloud) {
    /* OpenMesh: normals.size() == n_vertices, colors.size() >= n_vertices. */
    has_uv = 0;
    has_n = s->obj_vn_count == nv;
  }
  int has_c = all_colored;
  unsigned attr =
      (has_uv ? GF_MESH_UV : 0) | (has_n ? GF_MESH_NORMAL : 0) | (has_c ? GF_MESH_COLOR : 0);
  gf_mesh *m = NULL;
  gf_status st = gf_mesh_create(nv, 0, attr, &m, s->err);
  if (st) {
    gf_error_prefix(s->err, s->name);
    return st;
  }
  /* The scan's arrays become the mesh's (no copy). */
  double *pos = realloc(s->pos, 3 * nv * sizeof *pos);
  if (pos) {
    free(m->positions);
    m->positions = pos;
    s->pos = NULL;
  } else {
    memcpy(m->positions, s->pos, 3 * nv * sizeof *m->positions);
  }
  scan_give_tris(s, m);
  s->mesh = m;
  if (cloud) {
    if (has_n)
      memcpy(m->normals, s->obj_vn, 3 * nv * sizeof *m->normals);
    if (has_c)
      memcpy(m->colors, s->obj_vc, 3 * nv * sizeof *m->colors);
    return GF_OK;
  }
  if (has_c) {
    /* OpenMesh hands each shown face's corners their v line's colour: the
     * vertices of every triangle but the repeating faces' get theirs. */
    size_t r = 0;
    for (size_t t = 0; t < m->face_count; t++) {
      if (r < s->repeat_count && t == s->repeats[r].at) {
        t += s->repeats[r++].len - 1;
        continue;
      }
      for (int k = 0; k < 3; k++) {
        size_t v = m->faces[3 * t + (size_t)k];
        memcpy(m->colors + 3 * v, s->obj_vc + 3 * v, 3 * sizeof *m->colors);
      }
    }
  }
  if (!has_uv && !has_n)
    return GF_OK;
  unsigned char *set = calloc(2 * nv + 1, 1); /* uv, normal flags */
  float *uv = has_uv ? calloc(2 * nv + 1, sizeof *uv) : NULL;
  if (!set || (has_uv && !uv)) {
    free(set);
    free(uv);
    return scan_nomem(s);
  }
  unsigned char *uv_set = set, *n_set = set + nv;
  size_t conflicts = 0;
  for (size_t i = 0; i < nc; i++) {
    uint32_t v = c[3 * i], t = c[3 * i + 1], n = c[3 * i + 2];
    if (t != UINT32_MAX)
      set_first(uv, uv_set, v, s->obj_vt + 3 * (size_t)t, 2, &conflicts);
    if (n != UINT32_MAX)
      set_first(m->normals, n_set, v, s->obj_vn + 3 * (size_t)n, 3, NULL);
  }
  if (uv)
    for (size_t i = 0; i < 2 * nv; i++)
      m->uv[i] = uv[i];
  m->uv_conflicts = conflicts;
  free(set);
  free(uv);
  return GF_OK;
}
