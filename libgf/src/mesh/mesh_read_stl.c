/* The STL scanner (mesh_scan.h): binary checked, ASCII converted. */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mesh_scan.h"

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
  gf_status st = scan_no_nul(s, "STL");
  if (st)
    return st;
  bytes out = {0};
  char q[40];
  unsigned char zero[84] = {0};
  if (put(&out, zero, 84))
    return scan_nomem(s);
  const char *p = s->data, *end = s->data + s->size;
  size_t line = 0, facets = 0;
  /* States: 0 outside a solid, 1 in a solid, 2 after facet, 3 in the loop
   * (k vertices read), 4 after endloop. */
  int state = 0, k = 0;
  float tri[12];
  while (p < end) {
    lexer lx = scan_line(s, &p, ++line);
    token w, t[4];
    if (!scan_lex(&lx, &w))
      continue;
    int nt = 0;
    while (nt < 4 && scan_lex(&lx, &t[nt]))
      nt++;
    if (state == 0) {
      if (!stl_word(&w, "solid"))
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'solid', found %s", s->name, line,
                  scan_quote(&w, q));
      state = 1;
    } else if (state == 1) {
      if (stl_word(&w, "endsolid")) {
        state = 0;
      } else if (stl_word(&w, "facet")) {
        if (nt != 4 || !stl_word(&t[0], "normal"))
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'facet normal nx ny nz'", s->name, line);
        for (int c = 0; c < 3; c++) {
          if (scan_parse_real(t[1 + c].p, t[1 + c].n, NULL, &tri[c]) == NUM_BAD)
            SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: normal %s is not a number", s->name, line,
                      scan_quote(&t[1 + c], q));
        }
        if (facets >= s->max_elements)
          SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu faces", s->name, line,
                    s->max_elements);
        state = 2;
      } else {
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'facet' or 'endsolid', found %s", s->name,
                  line, scan_quote(&w, q));
      }
    } else if (state == 2) {
      if (!stl_word(&w, "outer") || nt != 1 || !stl_word(&t[0], "loop"))
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'outer loop'", s->name, line);
      state = 3, k = 0;
    } else if (state == 3 && k < 3) {
      if (!stl_word(&w, "vertex") || nt != 3)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'vertex x y z', found %s", s->name, line,
                  scan_quote(&w, q));
      for (int c = 0; c < 3; c++) {
        float *f = &tri[3 + 3 * k + c];
        int kind = scan_parse_real(t[c].p, t[c].n, NULL, f);
        if (kind == NUM_BAD)
          SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: coordinate %s is not a number", s->name, line,
                    scan_quote(&t[c], q));
        if (kind == NUM_NONFINITE)
          SCAN_FAIL(GF_ERR_FORMAT,
                    "%s: line %zu: non-finite coordinate %s (STL vertices are welded by position, "
                    "which NaN and infinity do not allow)",
                    s->name, line, scan_quote(&t[c], q));
      }
      k++;
    } else if (state == 3) {
      if (!stl_word(&w, "endloop"))
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'endloop' after 3 vertices", s->name,
                  line);
      state = 4;
    } else {
      if (!stl_word(&w, "endfacet"))
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: expected 'endfacet'", s->name, line);
      for (int c = 0; c < 12; c++)
        if (put_f32(&out, tri[c]))
          SCAN_NOMEM();
      if (put(&out, zero, 2))
        SCAN_NOMEM();
      facets++;
      state = 1;
    }
  }
  if (state != 0)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends inside a %s", s->name, line,
              state == 1 ? "solid" : "facet");
  if (facets == 0)
    SCAN_FAIL(GF_ERR_FORMAT, "%s: the STL file holds no triangles", s->name);
  out.p[80] = (unsigned char)facets, out.p[81] = (unsigned char)(facets >> 8);
  out.p[82] = (unsigned char)(facets >> 16), out.p[83] = (unsigned char)(facets >> 24);
  s->triangles = facets;
  scan_take(s, &out);
  st = GF_OK;
done:
  free(out.p);
  return st;
}

gf_status scan_stl(scan *s) {
  const unsigned char *d = (const unsigned char *)s->data;
  if (s->size >= 84) {
    uint64_t n = mesh_stl_count(d);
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
    uint64_t n = mesh_stl_count(d);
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
