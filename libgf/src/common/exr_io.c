/* The one OpenEXR wrapper (common/exr_io.h). */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include "common/exr_io.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Writes to memory stop here: far beyond any image or field libgf makes. */
#define MAX_MEMORY_OUT ((uint64_t)1 << 40)

/* ---- Streams ------------------------------------------------------------- */

static void on_exr_error(exr_const_context_t ctx, exr_result_t code, const char *msg) {
  void *ud = NULL;
  if (exr_get_user_data(ctx, &ud) == EXR_ERR_SUCCESS && ud) {
    gf_exr_stream *s = ud;
    snprintf(s->msg, sizeof s->msg, "%s", msg ? msg : exr_get_default_error_message(code));
  }
}

void gf_exr_stream_memory_in(gf_exr_stream *s, const void *data, size_t size) {
  memset(s, 0, sizeof *s);
  s->fd = -1;
  s->data = data;
  s->size = size;
}

void gf_exr_stream_fd_in(gf_exr_stream *s, int fd, uint64_t size) {
  memset(s, 0, sizeof *s);
  s->fd = fd;
  s->size = size;
}

void gf_exr_stream_out(gf_exr_stream *s, int fd) {
  memset(s, 0, sizeof *s);
  s->fd = fd;
  struct stat st;
  s->direct = fd >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && lseek(fd, 0, SEEK_CUR) == 0;
}

void gf_exr_stream_free(gf_exr_stream *s) {
  free(s->buf);
  s->buf = NULL;
  s->len = s->cap = 0;
}

/* Memory: a read past the end fails (the chunk table points outside the
 * data); a descriptor: it reads short, as a file does. */
static int64_t stream_read(exr_const_context_t ctx, void *ud, void *buffer, uint64_t sz,
                           uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
  gf_exr_stream *s = ud;
  if (s->data) {
    if (offset > s->size)
      return -1;
    uint64_t n = s->size - offset < sz ? s->size - offset : sz;
    memcpy(buffer, s->data + offset, (size_t)n);
    return (int64_t)n;
  }
  if (offset >= s->size)
    return 0;
  if (sz > s->size - offset)
    sz = s->size - offset;
  unsigned char *p = buffer;
  uint64_t done = 0;
  while (done < sz) {
    ssize_t r = pread(s->fd, p + done, sz - done, (off_t)(offset + done));
    if (r < 0 && errno == EINTR)
      continue;
    if (r < 0) {
      error_cb(ctx, EXR_ERR_READ_IO, "read failed: %s", strerror(errno));
      return -1;
    }
    if (r == 0)
      break;
    done += (uint64_t)r;
  }
  return (int64_t)done;
}

static int64_t stream_size(exr_const_context_t ctx, void *ud) {
  (void)ctx;
  return (int64_t)((const gf_exr_stream *)ud)->size;
}

static int64_t write_direct(exr_const_context_t ctx, gf_exr_stream *s, const void *buffer,
                            uint64_t sz, uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
  const unsigned char *p = buffer;
  uint64_t left = sz;
  while (left) {
    ssize_t w = pwrite(s->fd, p, left, (off_t)offset);
    if (w < 0 && errno == EINTR)
      continue;
    if (w <= 0) {
      s->failed = errno ? errno : EIO;
      error_cb(ctx, EXR_ERR_WRITE_IO, "write failed: %s", strerror(s->failed));
      return -1;
    }
    p += w;
    offset += (uint64_t)w;
    left -= (uint64_t)w;
  }
  return (int64_t)sz;
}

static int64_t stream_write(exr_const_context_t ctx, void *ud, const void *buffer, uint64_t sz,
                            uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
  gf_exr_stream *s = ud;
  if (s->direct)
    return write_direct(ctx, s, buffer, sz, offset, error_cb);
  const uint64_t end = offset + sz;
  if (end < offset || end > MAX_MEMORY_OUT) {
    s->failed = ENOMEM;
    error_cb(ctx, EXR_ERR_OUT_OF_MEMORY, "out of memory");
    return -1;
  }
  if (end > s->cap) {
    size_t cap = s->cap ? s->cap : 1 << 16;
    while (cap < end)
      cap *= 2;
    unsigned char *b = realloc(s->buf, cap);
    if (!b) {
      s->failed = ENOMEM;
      error_cb(ctx, EXR_ERR_OUT_OF_MEMORY, "out of memory");
      return -1;
    }
    memset(b + s->cap, 0, cap - s->cap);
    s->buf = b;
    s->cap = cap;
  }
  memcpy(s->buf + offset, buffer, (size_t)sz);
  if (end > s->len)
    s->len = (size_t)end;
  return (int64_t)sz;
}

/* What reading and writing contexts share: the stream, the message
 * capture and the bound on the image's sides (0: OpenEXR's default). */
static exr_context_initializer_t initializer(gf_exr_stream *s, int max_image) {
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = s;
  init.error_handler_fn = on_exr_error;
  init.max_image_width = max_image;
  init.max_image_height = max_image;
  s->msg[0] = 0;
  return init;
}

exr_result_t gf_exr_start_read(exr_context_t *ctx, const char *name, gf_exr_stream *s,
                               int max_image, int max_tile) {
  exr_context_initializer_t init = initializer(s, max_image);
  init.read_fn = stream_read;
  init.size_fn = stream_size;
  init.max_tile_width = max_tile;
  init.max_tile_height = max_tile;
  init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
  *ctx = NULL;
  exr_result_t rv = exr_start_read(ctx, name, &init);
  if (rv == EXR_ERR_SUCCESS && s->msg[0]) {
    exr_finish(ctx);
    *ctx = NULL;
    rv = EXR_ERR_INVALID_ATTR;
  }
  return rv;
}

exr_result_t gf_exr_start_write(exr_context_t *ctx, const char *name, gf_exr_stream *s,
                                int max_image) {
  exr_context_initializer_t init = initializer(s, max_image);
  init.write_fn = stream_write;
  *ctx = NULL;
  return exr_start_write(ctx, name, EXR_WRITE_FILE_DIRECTLY, &init);
}

const char *gf_exr_why(const gf_exr_stream *s, exr_result_t rv) {
  return s && s->msg[0] ? s->msg : exr_get_default_error_message(rv);
}

int gf_exr_lossless(exr_compression_t c) {
  return c == EXR_COMPRESSION_NONE || c == EXR_COMPRESSION_RLE || c == EXR_COMPRESSION_ZIPS ||
         c == EXR_COMPRESSION_ZIP || c == EXR_COMPRESSION_PIZ;
}

const char *gf_exr_compression_name(int c) {
  static const char *names[] = {"none",  "rle", "zips", "zip",  "piz",
                                "pxr24", "b44", "b44a", "dwaa", "dwab"};
  return c >= 0 && c < (int)(sizeof names / sizeof *names) ? names[c] : "unknown";
}

/* ---- Header attributes ------------------------------------------------------ */

static int hex_digit(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  return -1;
}

int gf_exr_get_hex64(exr_context_t ctx, const char *name, uint64_t *v) {
  int32_t len = 0;
  const char *str = NULL;
  if (exr_attr_get_string(ctx, 0, name, &len, &str) != EXR_ERR_SUCCESS || !str || len != 16)
    return 0;
  uint64_t h = 0;
  for (int i = 0; i < 16; i++) {
    int d = hex_digit(str[i]);
    if (d < 0)
      return -1;
    h = h << 4 | (uint64_t)d;
  }
  *v = h;
  return 1;
}

exr_result_t gf_exr_set_hex64(exr_context_t ctx, int part, const char *name, uint64_t v) {
  char hex[17];
  snprintf(hex, sizeof hex, "%016llx", (unsigned long long)v);
  return exr_attr_set_string(ctx, part, name, hex);
}

int gf_exr_get_v3d(exr_context_t ctx, const char *name, double v[3]) {
  exr_attr_v3d_t a;
  exr_result_t rv = exr_attr_get_v3d(ctx, 0, name, &a);
  if (rv == EXR_ERR_NO_ATTR_BY_NAME)
    return 0;
  if (rv != EXR_ERR_SUCCESS)
    return -1;
  for (int k = 0; k < 3; k++)
    v[k] = a.arr[k];
  return 1;
}

exr_result_t gf_exr_set_v3d(exr_context_t ctx, int part, const char *name, const double v[3]) {
  exr_attr_v3d_t a = {{{v[0], v[1], v[2]}}};
  return exr_attr_set_v3d(ctx, part, name, &a);
}

exr_result_t gf_exr_set_v3f(exr_context_t ctx, int part, const char *name, const float v[3]) {
  exr_attr_v3f_t a = {{{v[0], v[1], v[2]}}};
  return exr_attr_set_v3f(ctx, part, name, &a);
}

/* ---- Chunks ------------------------------------------------------------------ */

void gf_exr_channel_floats(exr_coding_channel_info_t *cc, int decoding, void *ptr, int32_t pixel,
                           int32_t line) {
  if (decoding)
    cc->decode_to_ptr = ptr;
  else
    cc->encode_from_ptr = ptr;
  cc->user_pixel_stride = pixel;
  cc->user_line_stride = line;
  cc->user_bytes_per_element = 4;
  cc->user_data_type = EXR_PIXEL_FLOAT;
}
