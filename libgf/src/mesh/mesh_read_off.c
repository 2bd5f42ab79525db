/* The OFF scanner (mesh_scan.h): any OFF to the canonical ASCII one. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesh_scan.h"

gf_status scan_off(scan *s) {
  gf_status st;
  lexer lx = {s->data, s->data, s->data + s->size, 1, 1};
  token t;
  char q[40];
  bytes out = {0};
  if (!scan_lex(&lx, &t))
    return gf_error_set(s->err, GF_ERR_FORMAT, "%s: an empty file", s->name);
  size_t kn = mesh_off_keyword(t.p, t.p + t.n);
  if (!kn || kn != t.n)
    return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: not an OFF file (%s)", s->name,
                        t.line, scan_quote(&t, q));
  int st_uv = t.p[0] == 'S', normals = 0;
  for (size_t i = st_uv ? 2 : 0; i < t.n - 3; i++) {
    if (t.p[i] == '4' || t.p[i] == 'n')
      return gf_error_set(s->err, GF_ERR_UNSUPPORTED,
                          "%s: line %zu: %s (homogeneous or n-dimensional) is not supported",
                          s->name, t.line, scan_quote(&t, q));
    if (t.p[i] == 'N')
      normals = 1;
  }
  size_t header_line = t.line;
  unsigned long long count[3] = {0, 0, 0};
  for (int k = 0; k < 3; k++) {
    const char *before = lx.p;
    size_t before_line = lx.line;
    if (!scan_lex(&lx, &t))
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
    long long v = scan_parse_int(t.p, t.n, &ok);
    if (!ok || v < 0)
      return gf_error_set(s->err, GF_ERR_FORMAT, "%s: line %zu: %s count %s is not a count",
                          s->name, t.line,
                          k == 0   ? "vertex"
                          : k == 1 ? "face"
                                   : "edge",
                          scan_quote(&t, q));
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
  if ((st = scan_no_nul(s, "OFF")))
    return st;
  scan_skip_line(&lx);

  char head[96];
  int hn = snprintf(head, sizeof head, "OFF\n%llu %llu 0\n", nv, nf);
  if (put(&out, head, (size_t)hn))
    SCAN_NOMEM();
  for (unsigned long long i = 0; i < nv; i++) {
    double xyz[3];
    for (int k = 0; k < 3; k++) {
      if (!scan_lex(&lx, &t))
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends in vertex %llu of %llu", s->name,
                  lx.line, i, nv);
      float f;
      int kind = scan_parse_real(t.p, t.n, &xyz[k], &f);
      if (kind == NUM_BAD)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: coordinate %s of vertex %llu is not a number",
                  s->name, t.line, scan_quote(&t, q), i);
      if (kind == NUM_NONFINITE) {
        if ((st = scan_add_patch(s, (size_t)i, k, f)))
          goto done;
        if (put(&out, "0", 1))
          SCAN_NOMEM();
      } else if (put(&out, t.p, t.n)) {
        SCAN_NOMEM();
      }
      if (put(&out, k < 2 ? " " : "\n", 1))
        SCAN_NOMEM();
    }
    if ((st = scan_add_pos(s, xyz)))
      goto done;
    /* Normals, colours and texture coordinates follow on the same line;
     * OpenMesh reads OFF header flags only from files it opens itself, so
     * they are not passed on. */
    (void)normals, (void)st_uv;
    scan_skip_line(&lx);
  }
  for (unsigned long long i = 0; i < nf; i++) {
    if (!scan_lex(&lx, &t))
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends before face %llu of %llu", s->name,
                lx.line, i, nf);
    int ok;
    long long n = scan_parse_int(t.p, t.n, &ok);
    if (!ok || n < 3)
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu has %s vertices, it needs 3 or more",
                s->name, t.line, i, scan_quote(&t, q));
    if ((uint64_t)n > (uint64_t)(lx.end - lx.p))
      SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu claims %lld vertices", s->name, t.line, i,
                n);
    if (s->triangles + (size_t)(n - 2) > s->max_elements)
      SCAN_FAIL(GF_ERR_LIMIT, "%s: line %zu: more than %zu faces", s->name, t.line,
                s->max_elements);
    if (put(&out, t.p, t.n))
      SCAN_NOMEM();
    for (long long c = 0; c < n; c++) {
      if (!scan_lex(&lx, &t))
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: the file ends in face %llu", s->name, lx.line, i);
      long long v = scan_parse_int(t.p, t.n, &ok);
      if (!ok)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu: vertex index %s is not an integer",
                  s->name, t.line, i, scan_quote(&t, q));
      if (v < 0 || (unsigned long long)v >= nv)
        SCAN_FAIL(GF_ERR_FORMAT, "%s: line %zu: face %llu names vertex %lld of %llu", s->name,
                  t.line, i, v, nv);
      if (put(&out, " ", 1) || put(&out, t.p, t.n))
        SCAN_NOMEM();
    }
    if (put(&out, "\n", 1))
      SCAN_NOMEM();
    s->triangles += (size_t)(n - 2);
    scan_skip_line(&lx); /* face colours */
  }
  s->vertices = (size_t)nv;
  scan_take(s, &out);
  st = GF_OK;
done:
  free(out.p);
  return st;
}
