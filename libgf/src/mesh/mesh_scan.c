/* The scanners' shared tools (mesh_scan.h): growing arrays, numbers as
 * OpenMesh's text readers parse them, the lexer and message quoting. */
#include <ctype.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "mesh_scan.h"

void scan_free(scan *s) {
  free(s->input);
  free(s->pos);
  free(s->patches);
  free(s->repeats);
  free(s->repeat_tris);
  free(s->obj_vt);
  free(s->obj_vn);
  free(s->obj_vc);
  free(s->obj_corners);
  free(s->tris);
  gf_mesh_free(s->mesh);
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

/* Exact powers of ten in binary64 (10^22 is the last one). */
static const double pow10_exact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* Appends the digits at *p to m (digits counts the significant ones, leading
 * zeros aside); returns how many it read, or -1 past 19 significant digits
 * (m would overflow: parse_fast leaves those to the slow path). */
static int take_digits(const char **p, const char *end, uint64_t *m, int *digits) {
  int read = 0;
  for (const char *c = *p; c < end && (unsigned)(*c - '0') < 10; c++, read++) {
    if (*digits || *c != '0')
      ++*digits;
    if (*digits > 19)
      return -1;
    *m = *m * 10 + (uint64_t)(*c - '0');
  }
  *p += read;
  return read;
}

/* The common decimal ([+-]digits[.digits][e[+-]digits]) without strtod.
 * At most 15 significant digits and a decimal exponent within 22: the digits
 * are an exact double m, and m * 10^e or m / 10^-e is one correctly rounded
 * operation, so *d is strtod's value (Clinger's fast path). 16 to 19 digits
 * (what shortest round-trip printing writes, gf's own files) and exponents
 * within 27: m and 10^e are exact in x87's 64-bit long double, the one
 * long double operation is within half an ulp of it, and rounding that to
 * double is strtod's rounding unless the long double lies within a few of
 * its ulps of a double halfway point: those return 0. *f must be strtof's:
 * (float)*d is, unless *d lies exactly halfway between two floats (rounding
 * twice could then differ from rounding once): those few return 0 too and
 * take the slow path, as does anything else this does not cover. */
static int parse_fast(const char *s, size_t n, double *d, float *f) {
  const char *p = s, *end = s + n;
  int neg = 0;
  if (n >= 256)
    return 0; /* the slow path refuses these */
  if (p < end && (*p == '+' || *p == '-'))
    neg = *p++ == '-';
  uint64_t m = 0;
  int digits = 0, exp10 = 0;
  int whole = take_digits(&p, end, &m, &digits), any = whole > 0;
  if (whole < 0)
    return 0;
  if (p < end && *p == '.') {
    p++;
    int frac = take_digits(&p, end, &m, &digits);
    if (frac < 0)
      return 0;
    exp10 -= frac;
    any |= frac > 0;
  }
  if (!any)
    return 0;
  if (p < end && (*p == 'e' || *p == 'E')) {
    p++;
    int eneg = 0, e = 0, edigits = 0;
    if (p < end && (*p == '+' || *p == '-'))
      eneg = *p++ == '-';
    while (p < end && (unsigned)(*p - '0') < 10) {
      if (e > 1000)
        return 0;
      e = e * 10 + (*p - '0');
      p++, edigits++;
    }
    if (!edigits)
      return 0;
    exp10 += eneg ? -e : e;
  }
  if (p != end)
    return 0;
  double v;
  if (digits <= 15 && exp10 <= 22 && exp10 >= -22) {
    v = (double)m; /* exact: m < 10^15 < 2^53 */
    v = exp10 >= 0 ? v * pow10_exact[exp10] : v / pow10_exact[-exp10];
  } else {
#if LDBL_MANT_DIG >= 64
    /* 10^e for e >= 0 is exact; 10^-e is rounded once, so the product is
     * within 2^-63 of m 10^e, relatively. When both ends of m 10^e's
     * possible range (widened to 2^-60) round to the same double, so does
     * m 10^e (rounding is monotonic). */
    static const long double p10[28] = {
        1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
        1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
        1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
    static const long double n10[28] = {
        1e-0L,  1e-1L,  1e-2L,  1e-3L,  1e-4L,  1e-5L,  1e-6L,  1e-7L,  1e-8L,  1e-9L,
        1e-10L, 1e-11L, 1e-12L, 1e-13L, 1e-14L, 1e-15L, 1e-16L, 1e-17L, 1e-18L, 1e-19L,
        1e-20L, 1e-21L, 1e-22L, 1e-23L, 1e-24L, 1e-25L, 1e-26L, 1e-27L};
    if (exp10 > 27 || exp10 < -27)
      return 0;
    long double l = (long double)m * (exp10 >= 0 ? p10[exp10] : n10[-exp10]);
    v = (double)l;
    if ((double)(l * (1 + 0x1p-60L)) != v || (double)(l * (1 - 0x1p-60L)) != v)
      return 0;
#else
    return 0;
#endif
  }
  if (neg)
    v = -v;
  /* The decimal is within 2^-53 of v, relatively: when both ends of a
   * wider range round to the same float, so does the decimal. */
  float r = (float)v;
  if ((float)(v * (1 + 0x1p-50)) != r || (float)(v * (1 - 0x1p-50)) != r)
    return 0;
  *d = v;
  *f = r;
  return 1;
}

int scan_parse_real(const char *s, size_t n, double *d, float *f) {
  {
    double dv;
    float fv;
    if (parse_fast(s, n, &dv, &fv)) {
      *f = fv;
      if (d)
        *d = dv;
      return NUM_FINITE;
    }
  }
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
    if ((unsigned)(s[i] - '0') >= 10)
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
