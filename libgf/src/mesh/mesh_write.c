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

/* glTF 2.0 binary (.glb): one mesh, one node, one triangle primitive; the
 * BIN chunk holds POSITION (float32 VEC3, with min and max), NORMAL,
 * TEXCOORD_0 (float32 VEC2, v down as stored), COLOR_0 (float32 VEC3) and
 * uint32 indices, in that order (formats/mesh.md, section 10.3). */
static void emit_json_string(writer *w, const char *s) {
  emit_str(w, "\"");
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    char e[8];
    if (c == '"' || c == '\\') {
      e[0] = '\\', e[1] = (char)c, e[2] = 0;
    } else if (c < 0x20) {
      snprintf(e, sizeof e, "\\u%04x", c);
    } else {
      e[0] = (char)c, e[1] = 0;
    }
    emit_str(w, e);
  }
  emit_str(w, "\"");
}

static void write_glb(writer *w, const gf_mesh *m, const char *comment, char *json, size_t cap) {
  size_t nv = m->vertex_count, nf = m->face_count;
  size_t off = 0, views = 0;
  char acc[1024], bv[1024], attr[256];
  size_t an = 0, bn = 0, tn = 0;
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < nv; v++)
    for (int k = 0; k < 3; k++) {
      float f = (float)m->positions[3 * v + (size_t)k];
      lo[k] = f < lo[k] ? f : lo[k];
      hi[k] = f > hi[k] ? f : hi[k];
    }
  struct {
    const char *name, *type;
    size_t comps;
    int present;
  } a[4] = {{"POSITION", "VEC3", 3, 1},
            {"NORMAL", "VEC3", 3, m->normals != NULL},
            {"TEXCOORD_0", "VEC2", 2, m->uv != NULL},
            {"COLOR_0", "VEC3", 3, m->colors != NULL}};
  for (int i = 0; i < 4; i++) {
    if (!a[i].present)
      continue;
    size_t len = 4 * a[i].comps * nv;
    bn += (size_t)snprintf(bv + bn, sizeof bv - bn,
                           "%s{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"target\":34962}",
                           views ? "," : "", off, len);
    an += (size_t)snprintf(acc + an, sizeof acc - an,
                           "%s{\"bufferView\":%zu,\"componentType\":5126,\"count\":%zu,\"type\":\"%s\"",
                           views ? "," : "", views, nv, a[i].type);
    if (i == 0)
      an += (size_t)snprintf(acc + an, sizeof acc - an,
                             ",\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]", lo[0], lo[1],
                             lo[2], hi[0], hi[1], hi[2]);
    an += (size_t)snprintf(acc + an, sizeof acc - an, "}");
    tn += (size_t)snprintf(attr + tn, sizeof attr - tn, "%s\"%s\":%zu", tn ? "," : "",
                           a[i].name, views);
    off += len;
    views++;
  }
  bn += (size_t)snprintf(bv + bn, sizeof bv - bn,
                         ",{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"target\":34963}",
                         off, 12 * nf);
  an += (size_t)snprintf(acc + an, sizeof acc - an,
                         ",{\"bufferView\":%zu,\"componentType\":5125,\"count\":%zu,\"type\":"
                         "\"SCALAR\"}", views, 3 * nf);
  size_t bin = off + 12 * nf;
  /* The JSON, then padded with spaces to 4 bytes. */
  int n = snprintf(json, cap,
                   "{\"asset\":{\"version\":\"2.0\",\"generator\":\"gf " GF_VERSION_STRING "\"},"
                   "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
                   "\"meshes\":[{\"primitives\":[{\"attributes\":{%s},\"indices\":%zu,\"mode\":4}]}],"
                   "\"buffers\":[{\"byteLength\":%zu}],\"bufferViews\":[%s],\"accessors\":[%s]",
                   attr, views, bin, bv, acc);
  size_t jl = n > 0 && (size_t)n < cap ? (size_t)n : 0;
  /* The comment goes into the top-level "extras" as {"c": "..."}: its
   * escaped length is counted first, for the chunk header. */
  size_t comment_len = 0;
  if (comment)
    for (const char *c = comment; *c; c++)
      comment_len += (unsigned char)*c < 0x20 ? 6 : (*c == '"' || *c == '\\') ? 2 : 1;
  size_t total_json = jl + (comment ? 18 + comment_len : 0) + 1;
  size_t padded = (total_json + 3) & ~(size_t)3;
  unsigned char h[28];
  le32(h, 0x46546C67u);
  le32(h + 4, 2);
  le32(h + 8, (uint32_t)(12 + 8 + padded + 8 + bin));
  le32(h + 12, (uint32_t)padded);
  le32(h + 16, 0x4E4F534Au);
  emit(w, h, 20);
  emit(w, json, jl);
  if (comment) {
    emit_str(w, ",\"extras\":{\"c\":");
    emit_json_string(w, comment);
    emit_str(w, "}");
  }
  emit_str(w, "}");
  for (size_t k = total_json; k < padded; k++)
    emit_str(w, " ");
  le32(h, (uint32_t)bin);
  le32(h + 4, 0x004E4942u);
  emit(w, h, 8);
  for (size_t v = 0; v < nv; v++)
    for (int k = 0; k < 3; k++)
      emit_f32(w, (float)m->positions[3 * v + (size_t)k]);
  if (m->normals)
    for (size_t i = 0; i < 3 * nv; i++)
      emit_f32(w, m->normals[i]);
  if (m->uv)
    for (size_t i = 0; i < 2 * nv; i++)
      emit_f32(w, (float)m->uv[i]);
  if (m->colors)
    for (size_t i = 0; i < 3 * nv; i++)
      emit_f32(w, m->colors[i]);
  for (size_t i = 0; i < 3 * nf; i++) {
    unsigned char b[4];
    le32(b, m->faces[i]);
    emit(w, b, 4);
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
  if (format != GF_MESH_FORMAT_OBJ && format != GF_MESH_FORMAT_PLY &&
      format != GF_MESH_FORMAT_GLTF)
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "%s: writing %s is not supported (OBJ, PLY or glTF .glb)", path,
                        gf_mesh_format_name(format));
  if (format == GF_MESH_FORMAT_GLTF) {
    const char *dot = strrchr(path, '.');
    if (dot && !strchr(dot, '/') && strcmp(dot, ".gltf") == 0)
      return gf_error_set(err, GF_ERR_UNSUPPORTED,
                          "%s: gf writes binary glTF only: name the file .glb", path);
    /* glTF holds float32 and needs at least one triangle. */
    if (mesh->vertex_count == 0 || mesh->face_count == 0)
      return gf_error_set(err, GF_ERR_INVALID, "%s: glTF cannot hold a mesh without faces", path);
    for (size_t i = 0; i < 3 * mesh->vertex_count; i++)
      if (!isfinite((float)mesh->positions[i]))
        return gf_error_set(err, GF_ERR_INVALID,
                            "%s: vertex %zu is not finite as float32 (glTF positions)", path,
                            i / 3);
    if (mesh->vertex_count > (size_t)1 << 26 || mesh->face_count > (size_t)1 << 26)
      return gf_error_set(err, GF_ERR_LIMIT, "%s: a .glb is limited to 4 GiB", path);
  }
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
  char json[4096];
  if (format == GF_MESH_FORMAT_OBJ)
    write_obj(w, mesh, o.comment);
  else if (format == GF_MESH_FORMAT_GLTF)
    write_glb(w, mesh, o.comment, json, sizeof json);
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
