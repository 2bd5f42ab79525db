/* A glTF material's base-colour texture (gf/mesh.h, gf_mesh_read_base_color):
 * which image the primitives read use, its bytes (a bufferView, a data: URI
 * or a file inside the glTF's folder, under the buffers' rules), and the
 * decoded pixels. PNG goes through libpng's simplified API (sRGB to linear
 * 16 bits, as gf-gimage's --texture reads a PNG), JPEG through libjpeg (the
 * same sRGB curve, rounded to 16 bits the same way); either is checked
 * before anything is allocated for its pixels: dimensions at most 16384 a
 * side, and a short or corrupt image is an error, not a grey remainder. */
#include <math.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jpeglib.h>
#include <png.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_read_gltf.h"

#define MAX_SIDE 16384

void gf_mesh_texture_free(gf_mesh_texture *t) {
  if (!t)
    return;
  free(t->rgb);
  free(t);
}

/* ---- Which texture ------------------------------------------------------ */

typedef struct choice {
  long long material; /* the first primitive's, -1: none */
  long long mesh;
  size_t prim;
} choice;

static int same_texture(const gf_gltf_material *a, const gf_gltf_material *b) {
  return a->base_texture == b->base_texture && a->base_texcoord == b->base_texcoord &&
         memcmp(a->base_factor, b->base_factor, sizeof a->base_factor) == 0 &&
         a->has_transform == b->has_transform;
}

/* The one material whose base-colour texture every primitive read uses. */
static gf_status pick_material(reader *r, const instance *in, size_t count, choice *c) {
  const gf_gltf_doc *d = r->doc;
  int first = 1;
  c->material = -1;
  for (size_t k = 0; k < count; k++) {
    const gf_gltf_mesh *me = &d->meshes[in[k].mesh];
    for (size_t p = 0; p < me->primitive_count; p++) {
      long long mt = d->primitives[me->first_primitive + p].material;
      if (mt >= 0 && (size_t)mt >= d->material_count)
        return gltf_fail(r, GF_ERR_FORMAT, "meshes[%lld].primitives[%zu].material: %lld names no "
                         "material (%zu)", in[k].mesh, p, mt, d->material_count);
      const gf_gltf_material *m = mt >= 0 ? &d->materials[mt] : NULL;
      if (m && m->base_texture < 0)
        m = NULL, mt = -1;
      if (first) {
        *c = (choice){mt, in[k].mesh, p};
        first = 0;
        continue;
      }
      const gf_gltf_material *m0 = c->material >= 0 ? &d->materials[c->material] : NULL;
      if ((m == NULL) != (m0 == NULL) || (m && mt != c->material && !same_texture(m, m0)))
        return gltf_fail(r, GF_ERR_UNSUPPORTED,
                         "meshes[%lld].primitives[%zu]: another base-colour texture than "
                         "meshes[%lld].primitives[%zu]'s (one texture is read: pick a mesh "
                         "with --mesh)",
                         in[k].mesh, p, c->mesh, c->prim);
    }
  }
  if (c->material < 0)
    return gltf_fail(r, GF_ERR_INVALID,
                     "no primitive read has a base-colour texture "
                     "(materials[].pbrMetallicRoughness.baseColorTexture)");
  return GF_OK;
}

/* The image the material's texture names, checked. */
static gf_status pick_image(reader *r, long long mt, long long *image) {
  const gf_gltf_doc *d = r->doc;
  const gf_gltf_material *m = &d->materials[mt];
  if (m->base_texcoord != 0)
    return gltf_fail(r, GF_ERR_UNSUPPORTED,
                     "materials[%lld].pbrMetallicRoughness.baseColorTexture.texCoord: %lld "
                     "(only TEXCOORD_0 is read)",
                     mt, m->base_texcoord);
  for (int k = 0; k < 4; k++)
    if (m->bad_factor || !isfinite(m->base_factor[k]) || m->base_factor[k] < 0)
      return gltf_fail(r, GF_ERR_FORMAT,
                       "materials[%lld].pbrMetallicRoughness.baseColorFactor: not 4 finite "
                       "non-negative numbers",
                       mt);
  long long t = m->base_texture;
  if ((size_t)t >= d->texture_count)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "materials[%lld].pbrMetallicRoughness.baseColorTexture.index: %lld names "
                     "no texture (%zu)",
                     mt, t, d->texture_count);
  long long s = d->texture_sources[t];
  if (s < 0)
    return gltf_fail(r, GF_ERR_UNSUPPORTED,
                     "textures[%lld]: no source image (only PNG and JPEG sources are read)", t);
  if ((size_t)s >= r->image_count)
    return gltf_fail(r, GF_ERR_FORMAT, "textures[%lld].source: %lld names no image (%zu)", t, s,
                     r->image_count);
  *image = s;
  return GF_OK;
}

/* ---- Decoding ------------------------------------------------------------ */

/* 8-bit sRGB to linear, rounded to 16 bits as libpng's simplified API does
 * for PNG_FORMAT_LINEAR_RGB. */
static float srgb_linear(int c) {
  double x = c / 255.0;
  double l = x <= 0.04045 ? x / 12.92 : pow((x + 0.055) / 1.055, 2.4);
  return (float)floor(l * 65535 + 0.5) / 65535.0f;
}

static gf_status check_size(reader *r, long long img, const char *kind, unsigned long w,
                            unsigned long h) {
  if (w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE)
    return gltf_fail(r, GF_ERR_LIMIT, "images[%lld]: a %s of %lu x %lu pixels (at most %d x %d)",
                     img, kind, w, h, MAX_SIDE, MAX_SIDE);
  return GF_OK;
}

static gf_status decode_png(reader *r, long long img, const unsigned char *p, size_t n,
                            gf_mesh_texture *t) {
  png_image im;
  memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&im, p, n))
    return gltf_fail(r, GF_ERR_FORMAT, "images[%lld]: bad PNG: %s", img, im.message);
  gf_status st = check_size(r, img, "PNG", im.width, im.height);
  if (st) {
    png_image_free(&im);
    return st;
  }
  im.format = PNG_FORMAT_LINEAR_RGB;
  size_t count = (size_t)im.width * im.height * 3;
  uint16_t *px = malloc(count * sizeof *px);
  t->rgb = malloc(count * sizeof *t->rgb);
  if (!px || !t->rgb) {
    free(px);
    png_image_free(&im);
    return gltf_nomem(r);
  }
  if (!png_image_finish_read(&im, NULL, px, 0, NULL)) {
    free(px);
    return gltf_fail(r, GF_ERR_FORMAT, "images[%lld]: bad PNG: %s", img, im.message);
  }
  for (size_t i = 0; i < count; i++)
    t->rgb[i] = px[i] / 65535.0f;
  free(px);
  t->width = im.width;
  t->height = im.height;
  return GF_OK;
}

typedef struct jpeg_fail {
  struct jpeg_error_mgr mgr;
  jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
} jpeg_fail;

static void jpeg_error(j_common_ptr c) {
  jpeg_fail *f = (jpeg_fail *)c->err;
  f->mgr.format_message(c, f->message);
  longjmp(f->jump, 1);
}

/* libjpeg's warnings (a premature end of data, corrupt entropy data) would
 * leave grey rows behind: they fail the read too. */
static void jpeg_warning(j_common_ptr c, int level) {
  if (level < 0)
    jpeg_error(c);
}

static gf_status decode_jpeg(reader *r, long long img, const unsigned char *p, size_t n,
                             gf_mesh_texture *t) {
  struct jpeg_decompress_struct c;
  jpeg_fail f;
  unsigned char *volatile row = NULL;
  memset(&c, 0, sizeof c);
  c.err = jpeg_std_error(&f.mgr);
  f.mgr.error_exit = jpeg_error;
  f.mgr.emit_message = jpeg_warning;
  f.message[0] = 0;
  if (setjmp(f.jump)) {
    jpeg_destroy_decompress(&c);
    free(row);
    return gltf_fail(r, GF_ERR_FORMAT, "images[%lld]: bad JPEG: %s", img, f.message);
  }
  jpeg_create_decompress(&c);
  jpeg_mem_src(&c, p, (unsigned long)n);
  jpeg_read_header(&c, TRUE);
  gf_status st = check_size(r, img, "JPEG", c.image_width, c.image_height);
  if (st) {
    jpeg_destroy_decompress(&c);
    return st;
  }
  c.out_color_space = JCS_RGB;
  jpeg_start_decompress(&c);
  size_t w = c.output_width, h = c.output_height;
  row = malloc(3 * w);
  t->rgb = malloc(3 * w * h * sizeof *t->rgb);
  if (!row || !t->rgb || c.output_components != 3) {
    jpeg_destroy_decompress(&c);
    free(row);
    return row && t->rgb ? gltf_fail(r, GF_ERR_UNSUPPORTED, "images[%lld]: a JPEG of %d channels",
                                     img, c.output_components)
                         : gltf_nomem(r);
  }
  float lin[256];
  for (int k = 0; k < 256; k++)
    lin[k] = srgb_linear(k);
  while (c.output_scanline < h) {
    size_t y = c.output_scanline;
    JSAMPROW rows[1] = {row};
    jpeg_read_scanlines(&c, rows, 1);
    for (size_t i = 0; i < 3 * w; i++)
      t->rgb[3 * w * y + i] = lin[row[i]];
  }
  jpeg_finish_decompress(&c);
  jpeg_destroy_decompress(&c);
  free(row);
  t->width = (uint32_t)w;
  t->height = (uint32_t)h;
  return GF_OK;
}

/* The image's bytes: its bufferView's, or its URI's (*owned malloc'd). */
static gf_status image_bytes(reader *r, long long img, const unsigned char **p, size_t *n,
                             unsigned char **owned) {
  const struct scanned_image *im = &r->images[img];
  char user[40];
  snprintf(user, sizeof user, "images[%lld]", img);
  *owned = NULL;
  if (im->view == -2)
    return gltf_fail(r, GF_ERR_FORMAT, "images[%lld].bufferView: not an index", img);
  if ((im->view >= 0) == (im->uri != NULL))
    return gltf_fail(r, GF_ERR_FORMAT, "images[%lld]: needs either a uri or a bufferView", img);
  if (im->view >= 0) {
    if ((size_t)im->view >= r->doc->view_count)
      return gltf_fail(r, GF_ERR_FORMAT, "images[%lld].bufferView: %lld names no buffer view (%zu)",
                       img, im->view, r->doc->view_count);
    return gltf_view_bytes(r, im->view, user, p, n);
  }
  gf_status st = gltf_uri_bytes(r, "images", (size_t)img, im->uri, owned, n);
  *p = *owned;
  return st;
}

gf_status gltf_base_color(reader *r, const instance *in, size_t count, gf_mesh_texture **out) {
  *out = NULL;
  choice c;
  long long img = -1;
  gf_status st = pick_material(r, in, count, &c);
  if (!st)
    st = pick_image(r, c.material, &img);
  if (st)
    return st;
  const unsigned char *p = NULL;
  unsigned char *owned = NULL;
  size_t n = 0;
  st = image_bytes(r, img, &p, &n, &owned);
  gf_mesh_texture *t = st ? NULL : calloc(1, sizeof *t);
  if (!st && !t)
    st = gltf_nomem(r);
  if (!st) {
    static const unsigned char png_magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    const char *mime = r->images[img].mime_type;
    if (n >= 8 && memcmp(p, png_magic, 8) == 0)
      st = decode_png(r, img, p, n, t);
    else if (n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff)
      st = decode_jpeg(r, img, p, n, t);
    else
      st = gltf_fail(r, GF_ERR_UNSUPPORTED,
                     "images[%lld]: not a PNG or JPEG image (mimeType '%.40s', %zu bytes)", img,
                     mime ? mime : "", n);
  }
  free(owned);
  if (st) {
    gf_mesh_texture_free(t);
    return st;
  }
  /* baseColorFactor's RGB; rows bottom first (glTF's v runs down). */
  const double *f = r->doc->materials[c.material].base_factor;
  size_t w = t->width, h = t->height;
  for (size_t y = 0; y < h / 2; y++)
    for (size_t i = 0; i < 3 * w; i++) {
      float a = t->rgb[3 * w * y + i];
      t->rgb[3 * w * y + i] = t->rgb[3 * w * (h - 1 - y) + i];
      t->rgb[3 * w * (h - 1 - y) + i] = a;
    }
  if (f[0] != 1 || f[1] != 1 || f[2] != 1)
    for (size_t i = 0; i < 3 * w * h; i++)
      t->rgb[i] = (float)(t->rgb[i] * f[i % 3]);
  snprintf(t->source, sizeof t->source, "images[%lld]", img);
  *out = t;
  return GF_OK;
}

/* ---- The entry point ------------------------------------------------------ */

gf_status mesh_read_input(const char *path, const gf_mesh_read_options *options, void **data,
                          size_t *size, const char **name, char **dir, gf_error *err) {
  *data = NULL;
  *dir = NULL;
  if (!path)
    return gf_error_set(err, GF_ERR_ARGUMENT, "no input path");
  gf_status st = gf_read_file(path, options ? options->max_bytes : 0, data, size, err);
  if (st)
    return st;
  *name = path;
  if (strcmp(path, "-") == 0) {
    *name = "standard input";
    return GF_OK;
  }
  const char *slash = strrchr(path, '/');
  size_t n = slash ? (size_t)(slash - path) : 1;
  if (!(*dir = malloc(n + 2))) {
    gf_free(*data);
    *data = NULL;
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", path);
  }
  if (!slash)
    strcpy(*dir, ".");
  else if (n == 0)
    strcpy(*dir, "/");
  else {
    memcpy(*dir, path, n);
    (*dir)[n] = 0;
  }
  return GF_OK;
}

gf_status gf_mesh_read_base_color(const char *path, const gf_mesh_read_options *options,
                                  gf_mesh_texture **out, gf_error *err) {
  *out = NULL;
  void *data = NULL;
  size_t size = 0;
  const char *name = NULL;
  char *dir = NULL;
  gf_status st = mesh_read_input(path, options, &data, &size, &name, &dir, err);
  if (st)
    return st;
  reader r = {0};
  r.name = name;
  r.dir = dir;
  r.err = err;
  r.max_elements = options && options->max_elements ? options->max_elements : GF_MESH_MAX_ELEMENTS;
  r.max_bytes = options && options->max_bytes ? options->max_bytes : (size_t)4 << 30;
  r.input_size = size;
  if (!mesh_gltf_sniff(data, size))
    st = gf_error_set(err, GF_ERR_UNSUPPORTED,
                      "%s: not a glTF file (only a glTF material names a base-colour texture)",
                      name);
  else
    st = gltf_parse(&r, data, size, 1);
  instance *in = NULL;
  size_t ni = 0;
  if (!st)
    st = gltf_check_doc(&r);
  if (!st)
    st = gltf_instances(&r, options, &in, &ni);
  if (!st)
    st = gltf_base_color(&r, in, ni, out);
  free(in);
  gltf_reader_free(&r);
  free(dir);
  gf_free(data);
  return st;
}
