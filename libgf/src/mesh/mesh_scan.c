/* The scanners' shared tools (mesh_scan.h): growing arrays, numbers as
 * OpenMesh's text readers parse them, the lexer and message quoting. */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mesh_scan.h"

void scan_free(scan *s) {
  free(s->input);
  free(s->pos);
  free(s->patches);
  free(s->repeats);
  free(s->repeat_tris);
}

gf_status scan_nomem(scan *s) {
  return gf_error_set(s->err, GF_ERR_NOMEM, "%s: out of memory", s->name);
}

gf_status scan_add_pos(scan *s, const double p[3]) {
  if (gf_array_grow((void **)&s->pos, &s->pos_cap, s->pos_count + 1, 3 * sizeof(double)))
    return scan_nomem(s);
  memcpy(s->pos + 3 * s->pos_count++, p, 3 * sizeof(double));
  return GF_OK;
}

gf_status scan_add_patch(scan *s, size_t vertex, int component, double value) {
  if (gf_array_grow((void **)&s->patches, &s->patch_cap, s->patch_count + 1, sizeof(patch)))
    return scan_nomem(s);
  s->patches[s->patch_count++] = (patch){vertex, component, value};
  return GF_OK;
}

int scan_parse_real(const char *s, size_t n, double *d, float *f) {
  char buf[256];
  if (n == 0 || n >= sizeof buf)
    return NUM_BAD;
  memcpy(buf, s, n);
  buf[n] = 0;
  const char *q = buf;
  int neg = 0;
  if (*q == '+' || *q == '-')
    neg = *q++ == '-';
  if (mesh_name_is(q, "nan")) {
    *f = NAN;
    if (d)
      *d = NAN;
    return NUM_NONFINITE;
  }
  if (mesh_name_is(q, "inf") || mesh_name_is(q, "infinity")) {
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
long long scan_parse_int(const char *s, size_t n, int *ok) {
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

/* The next token, across lines. Returns 0 at the end of the input. */
int scan_lex(lexer *lx, token *t) {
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
void scan_skip_line(lexer *lx) {
  while (lx->p < lx->end && *lx->p != '\n')
    lx->p++;
  if (lx->p < lx->end) {
    lx->p++;
    lx->line++;
  }
}

/* A token quoted for a message: at most 24 characters. */
const char *scan_quote(const token *t, char buf[40]) {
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

gf_status scan_no_nul(scan *s, const char *label) {
  const char *z = memchr(s->data, 0, s->size);
  if (!z)
    return GF_OK;
  return gf_error_set(s->err, GF_ERR_FORMAT, "%s: byte %zu: a NUL byte in a text %s file", s->name,
                      (size_t)(z - s->data), label);
}
