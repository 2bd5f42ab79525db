/* Mesh output (gf/mesh.h): OBJ and PLY (ASCII or binary little-endian).
 *
 * Text numbers use the shortest of %.15g, %.16g and %.17g (floats: %.6g to
 * %.9g) that reads back to the same value, so files stay small and
 * read(write(m)) is exact wherever the reader parses at the stored precision.
 * The output depends on the mesh and the options only (no dates, no names),
 * and goes through gf_atomic_open, so a failed write leaves nothing behind.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"

/* Output is formatted into this buffer and written in large blocks. */
typedef struct writer {
  FILE *fp;
  char buf[1 << 16];
  size_t n;
  int failed;
  int error; /* errno of the first failed write: names the cause (a full disk) */
} writer;

static void fail(writer *w) {
  if (!w->failed)
    w->error = errno;
  w->failed = 1;
}

static void flush(writer *w) {
  if (w->n && fwrite(w->buf, 1, w->n, w->fp) != w->n)
    fail(w);
  w->n = 0;
}

static void emit(writer *w, const void *p, size_t n) {
  if (w->n + n > sizeof w->buf)
    flush(w);
  if (n > sizeof w->buf) {
    if (fwrite(p, 1, n, w->fp) != n)
      fail(w);
    return;
  }
  memcpy(w->buf + w->n, p, n);
  w->n += n;
}

static void emit_str(writer *w, const char *s) {
  emit(w, s, strlen(s));
}

static int nonfinite(char *out, double v) {
  if (isnan(v))
    return (int)strlen(strcpy(out, "nan"));
  if (isinf(v))
    return (int)strlen(strcpy(out, v < 0 ? "-inf" : "inf"));
  return 0;
}

/* The shortest %.Ng that reads back as v. N = 15 already gives the shortest
 * string whenever one of 15 digits or fewer exists (%g drops the trailing
 * zeros), and if N digits round-trip so do N + 1 (the nearest (N+1)-digit
 * decimal is at least as close), so 16 is tried first: doubles that came
 * from float need 17, those typed by hand 15 or fewer. */
static int format_double(char *out, double v) {
  int n = nonfinite(out, v);
  if (n)
    return n;
  n = snprintf(out, 32, "%.16g", v);
  if (strtod(out, NULL) != v)
    return snprintf(out, 32, "%.17g", v);
  char tmp[32];
  int k = snprintf(tmp, sizeof tmp, "%.15g", v);
  if (k < n && strtod(tmp, NULL) == v) {
    memcpy(out, tmp, (size_t)k + 1);
    n = k;
  }
  return n;
}

static int format_float(char *out, float v) {
  int n = nonfinite(out, v);
  if (n)
    return n;
  for (int prec = 6; prec < 9; prec++) {
    n = snprintf(out, 32, "%.*g", prec, (double)v);
    if (strtof(out, NULL) == v)
      return n;
  }
  return snprintf(out, 32, "%.9g", (double)v);
}

/* A number after the separator `sep` (0 for none). */
static void emit_double(writer *w, char sep, double v) {
  char s[40];
  int k = sep != 0;
  s[0] = sep;
  int n = format_double(s + k, v);
  emit(w, s, (size_t)(n + k));
}

static void emit_float(writer *w, char sep, float v) {
  char s[40];
  s[0] = sep;
  int n = format_float(s + 1, v);
  emit(w, s, (size_t)n + 1);
}

static void emit_uint(writer *w, char sep, unsigned long v) {
  char s[32];
  int n = sizeof s;
  do
    s[--n] = (char)('0' + v % 10);
  while (v /= 10);
  s[--n] = sep;
  emit(w, s + n, sizeof s - (size_t)n);
}

static unsigned char color_byte(float c) {
  if (!(c > 0))
    return 0;
  if (c >= 1)
    return 255;
  return (unsigned char)lrintf(c * 255.0f);
}

/* The header comment on one line. */
static void emit_comment(writer *w, const char *prefix, const char *comment) {
  emit_str(w, prefix);
  for (const char *c = comment; *c; c++) {
    char ch = (*c == '\n' || *c == '\r') ? ' ' : *c;
    emit(w, &ch, 1);
  }
  emit_str(w, "\n");
}

static void write_obj(writer *w, const gf_mesh *m, const char *comment) {
  emit_str(w, "# gf " GF_VERSION_STRING "\n");
  if (comment)
    emit_comment(w, "# ", comment);
  for (size_t v = 0; v < m->vertex_count; v++) {
    const double *p = m->positions + 3 * v;
    emit_str(w, "v");
    for (int k = 0; k < 3; k++)
      emit_double(w, ' ', p[k]);
    if (m->colors)
      for (int k = 0; k < 3; k++)
        emit_float(w, ' ', m->colors[3 * v + k]);
    emit_str(w, "\n");
  }
  if (m->uv)
    for (size_t v = 0; v < m->vertex_count; v++) {
      emit_str(w, "vt");
      emit_double(w, ' ', m->uv[2 * v]);
      emit_double(w, ' ', m->uv[2 * v + 1]);
      emit_str(w, "\n");
    }
  if (m->normals)
    for (size_t v = 0; v < m->vertex_count; v++) {
      emit_str(w, "vn");
      for (int k = 0; k < 3; k++)
        emit_float(w, ' ', m->normals[3 * v + k]);
      emit_str(w, "\n");
    }
  /* Attributes are per vertex, so every corner uses the vertex's own index
   * for its vt and vn too. */
  for (size_t f = 0; f < m->face_count; f++) {
    emit_str(w, "f");
    for (int c = 0; c < 3; c++) {
      unsigned long i = (unsigned long)m->faces[3 * f + (size_t)c] + 1;
      emit_uint(w, ' ', i);
      if (m->uv && m->normals) {
        emit_uint(w, '/', i);
        emit_uint(w, '/', i);
      } else if (m->uv) {
        emit_uint(w, '/', i);
      } else if (m->normals) {
        emit_str(w, "/");
        emit_uint(w, '/', i);
      }
    }
    emit_str(w, "\n");
  }
}

static void le32(unsigned char *b, uint32_t v) {
  b[0] = (unsigned char)v, b[1] = (unsigned char)(v >> 8), b[2] = (unsigned char)(v >> 16),
  b[3] = (unsigned char)(v >> 24);
}

static void emit_f64(writer *w, double d) {
  uint64_t u;
  unsigned char b[8];
  memcpy(&u, &d, 8);
  for (int i = 0; i < 8; i++)
    b[i] = (unsigned char)(u >> (8 * i));
  emit(w, b, 8);
}

static void emit_f32(writer *w, float f) {
  uint32_t u;
  unsigned char b[4];
  memcpy(&u, &f, 4);
  le32(b, u);
  emit(w, b, 4);
}

static void write_ply(writer *w, const gf_mesh *m, int binary, const char *comment) {
  char line[96];
  emit_str(w, binary ? "ply\nformat binary_little_endian 1.0\n" : "ply\nformat ascii 1.0\n");
  emit_str(w, "comment gf " GF_VERSION_STRING "\n");
  if (comment)
    emit_comment(w, "comment ", comment);
  snprintf(line, sizeof line, "element vertex %zu\n", m->vertex_count);
  emit_str(w, line);
  emit_str(w, "property double x\nproperty double y\nproperty double z\n");
  if (m->normals)
    emit_str(w, "property float nx\nproperty float ny\nproperty float nz\n");
  if (m->uv)
    emit_str(w, "property double u\nproperty double v\n");
  if (m->colors)
    emit_str(w, "property uchar red\nproperty uchar green\nproperty uchar blue\n");
  snprintf(line, sizeof line, "element face %zu\n", m->face_count);
  emit_str(w, line);
  emit_str(w, "property list uchar uint vertex_indices\nend_header\n");
  for (size_t v = 0; v < m->vertex_count; v++) {
    const double *p = m->positions + 3 * v;
    if (binary) {
      for (int k = 0; k < 3; k++)
        emit_f64(w, p[k]);
      if (m->normals)
        for (int k = 0; k < 3; k++)
          emit_f32(w, m->normals[3 * v + k]);
      if (m->uv)
        for (int k = 0; k < 2; k++)
          emit_f64(w, m->uv[2 * v + k]);
      if (m->colors)
        for (int k = 0; k < 3; k++) {
          unsigned char c = color_byte(m->colors[3 * v + k]);
          emit(w, &c, 1);
        }
      continue;
    }
    for (int k = 0; k < 3; k++)
      emit_double(w, k ? ' ' : '\0', p[k]);
    if (m->normals)
      for (int k = 0; k < 3; k++)
        emit_float(w, ' ', m->normals[3 * v + k]);
    if (m->uv)
      for (int k = 0; k < 2; k++)
        emit_double(w, ' ', m->uv[2 * v + k]);
    if (m->colors)
      for (int k = 0; k < 3; k++)
        emit_uint(w, ' ', color_byte(m->colors[3 * v + k]));
    emit_str(w, "\n");
  }
  for (size_t f = 0; f < m->face_count; f++) {
    const uint32_t *t = m->faces + 3 * f;
    if (binary) {
      unsigned char b[13];
      b[0] = 3;
      for (int c = 0; c < 3; c++)
        le32(b + 1 + 4 * c, t[c]);
      emit(w, b, sizeof b);
    } else {
      emit_str(w, "3");
      for (int c = 0; c < 3; c++)
        emit_uint(w, ' ', t[c]);
      emit_str(w, "\n");
    }
  }
}

gf_status gf_mesh_write(const char *path, const gf_mesh *mesh, const gf_mesh_write_options *options,
                        gf_error *err) {
  if (!path || !*path)
    return gf_error_set(err, GF_ERR_ARGUMENT, "no output path");
  if (!mesh)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: no mesh to write", path);
  gf_mesh_write_options o = {0};
  if (options)
    o = *options;
  gf_mesh_format format = o.format ? o.format : gf_mesh_format_from_path(path);
  if (format == GF_MESH_FORMAT_AUTO)
    return gf_error_set(err, GF_ERR_ARGUMENT,
                        "%s: cannot tell the mesh format from the name: use .obj or .ply, or set "
                        "the format",
                        path);
  if (format != GF_MESH_FORMAT_OBJ && format != GF_MESH_FORMAT_PLY)
    return gf_error_set(err, GF_ERR_UNSUPPORTED, "%s: writing %s is not supported (OBJ or PLY)",
                        path, gf_mesh_format_name(format));
  if (mesh->vertex_count > GF_MESH_MAX_ELEMENTS || mesh->face_count > GF_MESH_MAX_ELEMENTS)
    return gf_error_set(err, GF_ERR_LIMIT, "%s: the mesh exceeds the limit of %zu elements", path,
                        (size_t)GF_MESH_MAX_ELEMENTS);
  /* A face naming no vertex would make a file no reader accepts. */
  for (size_t i = 0; i < 3 * mesh->face_count; i++)
    if (mesh->faces[i] >= mesh->vertex_count)
      return gf_error_set(err, GF_ERR_INVALID, "%s: face %zu names vertex %u of %zu", path, i / 3,
                          mesh->faces[i], mesh->vertex_count);

  gf_atomic_file *f = NULL;
  FILE *fp = NULL;
  gf_status s = gf_atomic_open(path, &f, &fp, err);
  if (s)
    return s;
  writer *w = malloc(sizeof *w);
  if (!w) {
    gf_atomic_abort(f);
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", path);
  }
  w->fp = fp;
  w->n = 0;
  w->failed = 0;
  w->error = 0;
  if (format == GF_MESH_FORMAT_OBJ)
    write_obj(w, mesh, o.comment);
  else
    write_ply(w, mesh, o.binary, o.comment);
  flush(w);
  int failed = w->failed || ferror(fp);
  int error = w->failed ? w->error : errno;
  free(w);
  if (failed) {
    gf_atomic_abort(f);
    return gf_error_set(err, GF_ERR_IO, "%s: write error: %s", path,
                        error ? strerror(error) : "unknown cause");
  }
  return gf_atomic_commit(f, err);
}
