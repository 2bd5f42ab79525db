/* Geometry field files (formats/field.md): scanline OpenEXR through
 * OpenEXRCore, the C API. Our own pread/pwrite stream carries the bytes, so
 * that output goes through gf_atomic_* and input is read from a descriptor
 * we opened (the size known, every read bounded). Chunks are compressed and
 * decompressed on several threads, each with its own pipeline; the writer
 * writes them in order, so the bytes do not depend on the thread count. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openexr.h>

#include "gf/field.h"
#include "gf/io.h"

#define DEFAULT_MAX_BYTES ((size_t)4 << 30)
#define MAX_THREADS 64
#define ZIP_LEVEL 1 /* zlib's fastest: ZIP already costs five times RLE's writing time */

/* ---- Streams -------------------------------------------------------------- */

typedef struct exr_io {
  int fd;
  int direct; /* writing: pwrite to fd; else gather in buf (a pipe) */
  unsigned char *buf;
  size_t len, cap;
  int failed;
  uint64_t size; /* reading: the file's size */
  char msg[512]; /* OpenEXR's last message */
} exr_io;

static void on_exr_error(exr_const_context_t ctx, exr_result_t code, const char *msg) {
  void *ud = NULL;
  if (exr_get_user_data(ctx, &ud) == EXR_ERR_SUCCESS && ud) {
    exr_io *io = ud;
    snprintf(io->msg, sizeof io->msg, "%s", msg ? msg : exr_get_default_error_message(code));
  }
}

static int64_t io_write(exr_const_context_t ctx, void *ud, const void *buffer, uint64_t sz,
                        uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
  exr_io *io = ud;
  if (io->direct) {
    const unsigned char *p = buffer;
    uint64_t left = sz;
    while (left) {
      ssize_t w = pwrite(io->fd, p, left, (off_t)offset);
      if (w < 0 && errno == EINTR)
        continue;
      if (w <= 0) {
        io->failed = errno ? errno : EIO;
        error_cb(ctx, EXR_ERR_WRITE_IO, "write failed: %s", strerror(io->failed));
        return -1;
      }
      p += w;
      offset += (uint64_t)w;
      left -= (uint64_t)w;
    }
    return (int64_t)sz;
  }
  if (offset + sz > io->cap) {
    size_t cap = io->cap ? io->cap : 1 << 20;
    while (cap < offset + sz)
      cap *= 2;
    unsigned char *b = realloc(io->buf, cap);
    if (!b) {
      io->failed = ENOMEM;
      error_cb(ctx, EXR_ERR_OUT_OF_MEMORY, "out of memory");
      return -1;
    }
    memset(b + io->cap, 0, cap - io->cap);
    io->buf = b;
    io->cap = cap;
  }
  memcpy(io->buf + offset, buffer, sz);
  if (offset + sz > io->len)
    io->len = offset + sz;
  return (int64_t)sz;
}

static int64_t io_read(exr_const_context_t ctx, void *ud, void *buffer, uint64_t sz,
                       uint64_t offset, exr_stream_error_func_ptr_t error_cb) {
  exr_io *io = ud;
  if (offset >= io->size)
    return 0;
  if (sz > io->size - offset)
    sz = io->size - offset;
  unsigned char *p = buffer;
  uint64_t done = 0;
  while (done < sz) {
    ssize_t r = pread(io->fd, p + done, sz - done, (off_t)(offset + done));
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

static int64_t io_size(exr_const_context_t ctx, void *ud) {
  (void)ctx;
  return (int64_t)((exr_io *)ud)->size;
}

static gf_status exr_fail(gf_error *err, gf_status st, const char *path, const exr_io *io,
                          exr_result_t rv, const char *what) {
  const char *m = io && io->msg[0] ? io->msg : exr_get_default_error_message(rv);
  return gf_error_set(err, st, "%s: %s: %s", path, what, m);
}

/* ---- The header ------------------------------------------------------------ */

static exr_compression_t exr_compression_of(gf_field_compression c) {
  switch (c) {
  case GF_FIELD_COMPRESSION_NONE: return EXR_COMPRESSION_NONE;
  case GF_FIELD_COMPRESSION_ZIPS: return EXR_COMPRESSION_ZIPS;
  case GF_FIELD_COMPRESSION_ZIP: return EXR_COMPRESSION_ZIP;
  case GF_FIELD_COMPRESSION_PIZ: return EXR_COMPRESSION_PIZ;
  case GF_FIELD_COMPRESSION_RLE:
  case GF_FIELD_COMPRESSION_DEFAULT:
  default: return EXR_COMPRESSION_RLE;
  }
}

static int is_lossless(exr_compression_t c) {
  return c == EXR_COMPRESSION_NONE || c == EXR_COMPRESSION_RLE || c == EXR_COMPRESSION_ZIPS ||
         c == EXR_COMPRESSION_ZIP || c == EXR_COMPRESSION_PIZ;
}

static int hex_digit(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  return -1;
}

/* Checks everything formats/field.md requires of a header. */
static gf_status read_header(exr_context_t ctx, const char *path, const exr_io *io,
                             gf_field_info *info, gf_error *err) {
  memset(info, 0, sizeof *info);
  int parts = 0;
  exr_storage_t storage;
  if (exr_get_count(ctx, &parts) != EXR_ERR_SUCCESS || parts != 1)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: a field file has exactly one part (found %d)",
                        path, parts);
  if (exr_get_storage(ctx, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: not a scanline EXR (a field must be one)", path);
  int32_t version = 0, n = 0, gsize = 0;
  if (exr_attr_get_int(ctx, 0, "gfFieldVersion", &version) != EXR_ERR_SUCCESS ||
      exr_attr_get_int(ctx, 0, "gfFieldN", &n) != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: not a geometry field (no int attributes gfFieldVersion, gfFieldN)",
                        path);
  if (version / 100 != GF_FIELD_FORMAT_VERSION / 100)
    return gf_error_set(err, GF_ERR_UNSUPPORTED,
                        "%s: field format version %d.%d (this build reads major version %d)", path,
                        version / 100, version % 100, GF_FIELD_FORMAT_VERSION / 100);
  if (n < GF_FIELD_MIN_N || n > GF_FIELD_MAX_N)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: gfFieldN = %d is out of range [%d, %d]", path, n,
                        GF_FIELD_MIN_N, GF_FIELD_MAX_N);
  const int32_t S = 6 * n * n;
  exr_attr_v3f_t bmin, bmax;
  if (exr_attr_get_v3f(ctx, 0, "gfBoxMin", &bmin) != EXR_ERR_SUCCESS ||
      exr_attr_get_v3f(ctx, 0, "gfBoxMax", &bmax) != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: no v3f attributes gfBoxMin and gfBoxMax", path);
  const float lo[3] = {bmin.x, bmin.y, bmin.z}, hi[3] = {bmax.x, bmax.y, bmax.z};
  for (int k = 0; k < 3; k++)
    if (!isfinite(lo[k]) || !isfinite(hi[k]) || !(lo[k] < hi[k]))
      return gf_error_set(err, GF_ERR_FORMAT,
                          "%s: gfBoxMin/gfBoxMax is not a finite box of positive size", path);
  double origin[3] = {0, 0, 0};
  exr_attr_v3d_t org;
  exr_result_t orv = exr_attr_get_v3d(ctx, 0, "gfOrigin", &org);
  if (orv == EXR_ERR_SUCCESS) {
    for (int k = 0; k < 3; k++)
      origin[k] = org.arr[k];
    if (!isfinite(origin[0]) || !isfinite(origin[1]) || !isfinite(origin[2]))
      return gf_error_set(err, GF_ERR_FORMAT, "%s: gfOrigin is not finite", path);
  } else if (orv != EXR_ERR_NO_ATTR_BY_NAME) {
    return gf_error_set(err, GF_ERR_FORMAT, "%s: gfOrigin must be a v3d attribute", path);
  }
  if (exr_attr_get_int(ctx, 0, "gfGimageSize", &gsize) != EXR_ERR_SUCCESS ||
      gsize < GF_GIMAGE_MIN_SIZE || gsize > GF_GIMAGE_MAX_SIZE)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: no valid int attribute gfGimageSize", path);
  int32_t hlen = 0;
  const char *hs = NULL;
  uint64_t hash = 0;
  if (exr_attr_get_string(ctx, 0, "gfGimageHash", &hlen, &hs) != EXR_ERR_SUCCESS || hlen != 16)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: no 16-digit string attribute gfGimageHash", path);
  for (int k = 0; k < 16; k++) {
    int d = hex_digit(hs[k]);
    if (d < 0)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: gfGimageHash is not lowercase hex", path);
    hash = hash << 4 | (uint64_t)d;
  }
  const exr_attr_chlist_t *ch = NULL;
  if (exr_get_channels(ctx, 0, &ch) != EXR_ERR_SUCCESS || !ch || ch->num_channels != 2)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: a field has exactly the channels U and V", path);
  for (int c = 0; c < 2; c++) {
    const exr_attr_chlist_entry_t *e = &ch->entries[c];
    const char *want = c == 0 ? "U" : "V"; /* OpenEXR keeps channels sorted by name */
    if (!e->name.str || strcmp(e->name.str, want) != 0 || e->pixel_type != EXR_PIXEL_FLOAT ||
        e->x_sampling != 1 || e->y_sampling != 1)
      return gf_error_set(err, GF_ERR_FORMAT,
                          "%s: a field has exactly the channels U and V, FLOAT, unsampled", path);
  }
  exr_attr_box2i_t dw, disp;
  if (exr_get_data_window(ctx, 0, &dw) != EXR_ERR_SUCCESS ||
      exr_get_display_window(ctx, 0, &disp) != EXR_ERR_SUCCESS)
    return exr_fail(err, GF_ERR_FORMAT, path, io, EXR_ERR_MISSING_REQ_ATTR, "windows");
  if (disp.min.x != 0 || disp.min.y != 0 || disp.max.x != S - 1 || disp.max.y != S - 1)
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: the display window must be (0,0)-(%d,%d) for n = %d", path, S - 1,
                        S - 1, n);
  if (dw.min.x != 0 || dw.max.x != S - 1 || dw.min.y < 0 || dw.max.y > S - 1 || dw.min.y > dw.max.y)
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: the data window must be whole rows of the %dx%d table", path, S, S);
  exr_compression_t comp;
  if (exr_get_compression(ctx, 0, &comp) != EXR_ERR_SUCCESS || !is_lossless(comp))
    return gf_error_set(err, GF_ERR_FORMAT,
                        "%s: a field must use a lossless compression (none, rle, zips, zip, piz)",
                        path);
  exr_lineorder_t lo_order;
  if (exr_get_lineorder(ctx, 0, &lo_order) != EXR_ERR_SUCCESS ||
      lo_order != EXR_LINEORDER_INCREASING_Y)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: a field's line order is INCREASING_Y", path);
  info->version = version;
  info->n = (uint32_t)n;
  info->samples = (uint32_t)S;
  info->row_begin = (uint32_t)dw.min.y;
  info->row_end = (uint32_t)dw.max.y + 1;
  memcpy(info->box_min, lo, sizeof lo);
  memcpy(info->box_max, hi, sizeof hi);
  memcpy(info->origin, origin, sizeof origin);
  info->gimage_size = (uint32_t)gsize;
  info->gimage_hash = hash;
  info->compression = (int)comp;
  return GF_OK;
}

/* ---- Reading ------------------------------------------------------------- */

typedef struct field_reader {
  const char *path;
  exr_context_t ctx;
  exr_io io;
  gf_field_info info;
  int lines; /* scanlines per chunk */
} field_reader;

static void reader_close(field_reader *r) {
  if (r->ctx)
    exr_finish(&r->ctx);
  if (r->io.fd >= 0)
    close(r->io.fd);
  r->ctx = NULL;
  r->io.fd = -1;
}

static gf_status reader_open(const char *path, field_reader *r, gf_error *err) {
  memset(r, 0, sizeof *r);
  r->path = path;
  r->io.fd = open(path, O_RDONLY | O_CLOEXEC);
  if (r->io.fd < 0)
    return gf_error_set(err, GF_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
  struct stat st;
  if (fstat(r->io.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(r->io.fd);
    r->io.fd = -1;
    return gf_error_set(err, GF_ERR_IO, "%s: not a regular file", path);
  }
  r->io.size = (uint64_t)st.st_size;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = &r->io;
  init.read_fn = io_read;
  init.size_fn = io_size;
  init.error_handler_fn = on_exr_error;
  init.max_image_width = 6 * GF_FIELD_MAX_N * GF_FIELD_MAX_N;
  init.max_image_height = 6 * GF_FIELD_MAX_N * GF_FIELD_MAX_N;
  init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;
  exr_result_t rv = exr_start_read(&r->ctx, path, &init);
  /* OpenEXR reports some invalid header values (a compression code it does
   * not know) and goes on with a default: such a header is corrupt. */
  if (rv == EXR_ERR_SUCCESS && r->io.msg[0]) {
    exr_finish(&r->ctx);
    rv = EXR_ERR_INVALID_ATTR;
  }
  if (rv != EXR_ERR_SUCCESS) {
    gf_status s = exr_fail(err, GF_ERR_FORMAT, path, &r->io, rv, "not a readable OpenEXR file");
    r->ctx = NULL;
    reader_close(r);
    return s;
  }
  gf_status s = read_header(r->ctx, path, &r->io, &r->info, err);
  int32_t lines = 0;
  if (s == GF_OK && (exr_get_scanlines_per_chunk(r->ctx, 0, &lines) != EXR_ERR_SUCCESS ||
                     lines < 1 || lines > 256))
    s = gf_error_set(err, GF_ERR_FORMAT, "%s: bad scanlines per chunk", path);
  if (s != GF_OK) {
    reader_close(r);
    return s;
  }
  r->lines = lines;
  return GF_OK;
}

/* Decodes rows [y0, y0 + count) (within the file's rows) into dst, S * 2
 * floats per row, using `scratch` (lines * S * 2 floats) for chunks that
 * stick out of the range. *pipe is the caller's pipeline (zeroed the first
 * time), freed by reader_pipe_free. */
typedef struct reader_pipe {
  exr_decode_pipeline_t dec;
  int init;
} reader_pipe;

static void reader_pipe_free(field_reader *r, reader_pipe *p) {
  if (p->init)
    exr_decoding_destroy(r->ctx, &p->dec);
  p->init = 0;
}

static gf_status reader_rows(field_reader *r, reader_pipe *p, uint32_t y0, uint32_t count,
                             float *dst, float *scratch, gf_error *err) {
  const uint32_t S = r->info.samples, L = (uint32_t)r->lines;
  const uint32_t first = r->info.row_begin;
  uint32_t y = y0;
  while (y < y0 + count) {
    uint32_t cy = first + (y - first) / L * L; /* the chunk's first row */
    exr_chunk_info_t ci;
    exr_result_t rv = exr_read_scanline_chunk_info(r->ctx, 0, (int)cy, &ci);
    if (rv != EXR_ERR_SUCCESS)
      return exr_fail(err, GF_ERR_FORMAT, r->path, &r->io, rv, "bad chunk");
    if (ci.start_y != (int32_t)cy || ci.height < 1 || (uint32_t)ci.height > L ||
        ci.width != (int32_t)S)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: chunk at row %u has a bad size", r->path, cy);
    uint32_t ch = (uint32_t)ci.height;
    uint32_t lo = y, hi = cy + ch < y0 + count ? cy + ch : y0 + count;
    int whole = lo == cy && hi == cy + ch;
    float *out = whole ? dst + 2 * (size_t)(cy - y0) * S : scratch;
    if (!p->init) {
      memset(&p->dec, 0, sizeof p->dec);
      rv = exr_decoding_initialize(r->ctx, 0, &ci, &p->dec);
      if (rv != EXR_ERR_SUCCESS)
        return exr_fail(err, GF_ERR_FORMAT, r->path, &r->io, rv, "cannot decode");
      p->init = 1;
    } else {
      rv = exr_decoding_update(r->ctx, 0, &ci, &p->dec);
      if (rv != EXR_ERR_SUCCESS)
        return exr_fail(err, GF_ERR_FORMAT, r->path, &r->io, rv, "cannot decode");
    }
    for (int c = 0; c < p->dec.channel_count; c++) {
      exr_coding_channel_info_t *cc = &p->dec.channels[c];
      int v = cc->channel_name && strcmp(cc->channel_name, "V") == 0;
      cc->decode_to_ptr = (uint8_t *)(out + v);
      cc->user_pixel_stride = 8;
      cc->user_line_stride = (int32_t)(8 * S);
      cc->user_bytes_per_element = 4;
      cc->user_data_type = EXR_PIXEL_FLOAT;
    }
    rv = exr_decoding_choose_default_routines(r->ctx, 0, &p->dec);
    if (rv == EXR_ERR_SUCCESS)
      rv = exr_decoding_run(r->ctx, 0, &p->dec);
    if (rv != EXR_ERR_SUCCESS)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: corrupt chunk at row %u: %s", r->path, cy,
                          r->io.msg[0] ? r->io.msg : exr_get_default_error_message(rv));
    if (!whole)
      memcpy(dst + 2 * (size_t)(lo - y0) * S, scratch + 2 * (size_t)(lo - cy) * S,
             (size_t)(hi - lo) * S * 2 * sizeof(float));
    y = hi;
  }
  return GF_OK;
}

/* Every entry is a miss (-1, -1) or a uv in [0,1]^2; same-face ones miss. */
static gf_status check_rows(const char *path, const gf_field_info *h, uint32_t y0, uint32_t count,
                            const float *uv, gf_error *err) {
  const uint32_t S = h->samples, nn = h->n * h->n;
  for (uint32_t r = 0; r < count; r++) {
    const uint32_t i = y0 + r, face = i / nn;
    const float *row = uv + 2 * (size_t)r * S;
    for (uint32_t j = 0; j < S; j++) {
      const float u = row[2 * j], v = row[2 * j + 1];
      int miss = u == GF_FIELD_MISS && v == GF_FIELD_MISS;
      int ok = miss || (u >= 0 && u <= 1 && v >= 0 && v <= 1);
      if (ok && !miss && j / nn == face)
        ok = 0;
      if (!ok)
        return gf_error_set(err, GF_ERR_FORMAT,
                            "%s: entry (%u, %u) = (%g, %g) is neither a uv in [0,1]^2 nor a "
                            "miss (-1, -1)%s",
                            path, i, j, u, v, j / nn == face ? " (same-face pairs miss)" : "");
    }
  }
  return GF_OK;
}

gf_status gf_field_read_info(const char *path, gf_field_info *info, gf_error *err) {
  field_reader r;
  gf_status s = reader_open(path, &r, err);
  if (s != GF_OK)
    return s;
  *info = r.info;
  reader_close(&r);
  return GF_OK;
}

static int online_cores(void) {
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n < 1 ? 1 : n > MAX_THREADS ? MAX_THREADS : (int)n;
}

typedef struct read_job {
  field_reader *r;
  gf_field *f;
  uint32_t chunk_rows;
  uint32_t chunks;
  atomic_uint next;
  atomic_int failed;
  pthread_mutex_t lock;
  gf_error err;
} read_job;

static void *read_worker(void *arg) {
  read_job *j = arg;
  const uint32_t S = j->f->samples;
  reader_pipe p = {0};
  float *scratch = malloc((size_t)j->r->lines * S * 2 * sizeof(float));
  gf_error e = {0};
  gf_status s = scratch ? GF_OK : gf_error_set(&e, GF_ERR_NOMEM, "out of memory");
  while (s == GF_OK && !atomic_load(&j->failed)) {
    uint32_t k = atomic_fetch_add(&j->next, 1u);
    if (k >= j->chunks)
      break;
    uint32_t y = j->f->row_begin + k * j->chunk_rows;
    uint32_t cnt = j->f->row_end - y < j->chunk_rows ? j->f->row_end - y : j->chunk_rows;
    float *dst = j->f->uv + 2 * (size_t)(y - j->f->row_begin) * S;
    s = reader_rows(j->r, &p, y, cnt, dst, scratch, &e);
    if (s == GF_OK)
      s = check_rows(j->r->path, &j->r->info, y, cnt, dst, &e);
  }
  if (s != GF_OK) {
    pthread_mutex_lock(&j->lock);
    if (!atomic_load(&j->failed))
      j->err = e;
    atomic_store(&j->failed, 1);
    pthread_mutex_unlock(&j->lock);
  }
  reader_pipe_free(j->r, &p);
  free(scratch);
  return NULL;
}

gf_status gf_field_read(const char *path, const gf_field_read_options *opt, gf_field **out,
                        gf_error *err) {
  *out = NULL;
  gf_field_read_options o = {0};
  if (opt)
    o = *opt;
  field_reader r;
  gf_status s = reader_open(path, &r, err);
  if (s != GF_OK)
    return s;
  uint32_t rb = r.info.row_begin, re = r.info.row_end;
  if (o.row_begin || o.row_end) {
    if (o.row_begin >= o.row_end || o.row_begin < rb || o.row_end > re) {
      reader_close(&r);
      return gf_error_set(err, GF_ERR_ARGUMENT, "%s: rows %u:%u are not within its rows %u:%u",
                          path, o.row_begin, o.row_end, rb, re);
    }
    rb = o.row_begin;
    re = o.row_end;
  }
  size_t max_bytes = o.max_bytes ? o.max_bytes : DEFAULT_MAX_BYTES;
  size_t bytes = gf_field_table_bytes(r.info.n, re - rb);
  if (bytes > max_bytes) {
    reader_close(&r);
    return gf_error_set(err, GF_ERR_LIMIT,
                        "%s: rows %u:%u of the field (n = %u) need %.1f MB, above the limit of "
                        "%.1f MB: read fewer rows",
                        path, rb, re, r.info.n, bytes / 1e6, max_bytes / 1e6);
  }
  gf_field *f = calloc(1, sizeof *f);
  if (f)
    f->uv = malloc(bytes);
  if (!f || !f->uv) {
    gf_field_free(f);
    reader_close(&r);
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory for %.1f MB", path, bytes / 1e6);
  }
  f->n = r.info.n;
  f->samples = r.info.samples;
  f->row_begin = rb;
  f->row_end = re;
  memcpy(f->box_min, r.info.box_min, sizeof f->box_min);
  memcpy(f->box_max, r.info.box_max, sizeof f->box_max);
  memcpy(f->origin, r.info.origin, sizeof f->origin);
  f->gimage_size = r.info.gimage_size;
  f->gimage_hash = r.info.gimage_hash;

  read_job j;
  memset(&j, 0, sizeof j);
  j.r = &r;
  j.f = f;
  /* Work units of whole chunks where the range allows: each worker decodes
   * the chunks its rows lie in. */
  j.chunk_rows = (uint32_t)r.lines * 4;
  j.chunks = (re - rb + j.chunk_rows - 1) / j.chunk_rows;
  atomic_init(&j.next, 0u);
  atomic_init(&j.failed, 0);
  pthread_mutex_init(&j.lock, NULL);
  int threads = o.threads > 0 ? o.threads : online_cores();
  if (threads > MAX_THREADS)
    threads = MAX_THREADS;
  if ((uint32_t)threads > j.chunks)
    threads = (int)j.chunks;
  pthread_t th[MAX_THREADS];
  int started[MAX_THREADS] = {0};
  for (int k = 1; k < threads; k++)
    started[k] = pthread_create(&th[k], NULL, read_worker, &j) == 0;
  read_worker(&j);
  for (int k = 1; k < threads; k++)
    if (started[k])
      pthread_join(th[k], NULL);
  pthread_mutex_destroy(&j.lock);
  reader_close(&r);
  if (atomic_load(&j.failed)) {
    gf_field_free(f);
    if (err)
      *err = j.err;
    return j.err.status ? j.err.status : GF_ERR_FORMAT;
  }
  *out = f;
  return GF_OK;
}

/* ---- Writing ------------------------------------------------------------- */

/* Gives rows [y, y + count) of the table: a pointer into the caller's table,
 * or `buf` (count * S * 2 floats) filled; NULL with err set on failure. */
typedef const float *(*row_fn)(void *user, int worker, uint32_t y, uint32_t count, float *buf,
                               gf_error *err);

typedef struct chunk_slot {
  void *data; /* adopted from the pipeline (the context's allocator: malloc) */
  size_t bytes;
  int ready;
} chunk_slot;

typedef struct write_job {
  exr_context_t ctx;
  const gf_field_info *h;
  row_fn rows;
  void *user;
  uint32_t lines; /* per chunk */
  uint32_t chunks;
  exr_compression_t comp;
  uint32_t batch_begin, batch_end;
  chunk_slot *slots; /* batch_end - batch_begin */
  atomic_uint next;
  atomic_int failed;
  pthread_mutex_t lock;
  gf_error err;
} write_job;

typedef struct write_worker {
  write_job *j;
  int index;
  exr_encode_pipeline_t enc;
  int init;
  float *buf;
} write_worker;

/* The pipeline's last stage: keep the chunk instead of writing it, so that
 * the chunks of a batch are compressed in parallel and written in order. */
static exr_result_t stash_chunk(exr_encode_pipeline_t *enc) {
  chunk_slot *slot = enc->encoding_user_data;
  exr_compression_t comp = EXR_COMPRESSION_NONE;
  exr_get_compression(enc->context, enc->part_index, &comp);
  if (comp != EXR_COMPRESSION_NONE && enc->compressed_buffer) {
    slot->data = enc->compressed_buffer;
    slot->bytes = enc->compressed_bytes;
    enc->compressed_buffer = NULL;
    enc->compressed_alloc_size = 0;
  } else {
    slot->data = enc->packed_buffer;
    slot->bytes = enc->packed_bytes;
    enc->packed_buffer = NULL;
    enc->packed_alloc_size = 0;
  }
  slot->ready = 1;
  return EXR_ERR_SUCCESS;
}

/* The pipeline asks to wait for its turn to write; it never writes (see
 * stash_chunk), so its turn is now. */
static exr_result_t no_wait(exr_encode_pipeline_t *enc) {
  (void)enc;
  return EXR_ERR_SUCCESS;
}

static void encode_batch(write_worker *w) {
  write_job *j = w->j;
  const uint32_t S = j->h->samples;
  gf_error e = {0};
  gf_status s = GF_OK;
  while (!atomic_load(&j->failed)) {
    uint32_t k = atomic_fetch_add(&j->next, 1u);
    if (k >= j->batch_end)
      break;
    uint32_t y = j->h->row_begin + k * j->lines;
    uint32_t cnt = j->h->row_end - y < j->lines ? j->h->row_end - y : j->lines;
    const float *rows = j->rows(j->user, w->index, y, cnt, w->buf, &e);
    if (!rows) {
      s = e.status ? e.status : GF_ERR_INTERNAL;
      break;
    }
    /* exr_write_scanline_chunk_info insists on being called in chunk order,
     * so the description is made here; it is what that call would give. */
    exr_chunk_info_t ci;
    memset(&ci, 0, sizeof ci);
    ci.idx = (int32_t)k;
    ci.start_x = 0;
    ci.start_y = (int32_t)y;
    ci.height = (int32_t)cnt;
    ci.width = (int32_t)S;
    ci.type = (uint8_t)EXR_STORAGE_SCANLINE;
    ci.compression = (uint8_t)j->comp;
    ci.unpacked_size = (uint64_t)cnt * S * 8;
    exr_result_t rv = w->init ? exr_encoding_update(j->ctx, 0, &ci, &w->enc)
                              : exr_encoding_initialize(j->ctx, 0, &ci, &w->enc);
    if (rv != EXR_ERR_SUCCESS) {
      s = gf_error_set(&e, GF_ERR_INTERNAL, "cannot encode chunk at row %u: %s", y,
                       exr_get_default_error_message(rv));
      break;
    }
    w->init = 1;
    for (int c = 0; c < w->enc.channel_count; c++) {
      exr_coding_channel_info_t *cc = &w->enc.channels[c];
      int v = cc->channel_name && strcmp(cc->channel_name, "V") == 0;
      cc->encode_from_ptr = (const uint8_t *)(rows + v);
      cc->user_pixel_stride = 8;
      cc->user_line_stride = (int32_t)(8 * S);
      cc->user_bytes_per_element = 4;
      cc->user_data_type = EXR_PIXEL_FLOAT;
    }
    rv = exr_encoding_choose_default_routines(j->ctx, 0, &w->enc);
    w->enc.write_fn = stash_chunk;
    w->enc.yield_until_ready_fn = no_wait;
    w->enc.encoding_user_data = &j->slots[k - j->batch_begin];
    if (rv == EXR_ERR_SUCCESS)
      rv = exr_encoding_run(j->ctx, 0, &w->enc);
    if (rv != EXR_ERR_SUCCESS) {
      s = gf_error_set(&e, GF_ERR_INTERNAL, "cannot compress chunk at row %u: %s", y,
                       exr_get_default_error_message(rv));
      break;
    }
  }
  if (s != GF_OK) {
    pthread_mutex_lock(&j->lock);
    if (!atomic_load(&j->failed))
      j->err = e;
    atomic_store(&j->failed, 1);
    pthread_mutex_unlock(&j->lock);
  }
}

/* Workers wait at a barrier for each batch. */
typedef struct write_pool {
  write_job *j;
  write_worker *w;
  int threads;
  pthread_mutex_t m;
  pthread_cond_t go, done;
  unsigned generation;
  int running;
  int quit;
} write_pool;

typedef struct pool_arg {
  write_pool *p;
  int k;
} pool_arg;

static void *pool_thread(void *arg) {
  pool_arg *a = arg;
  write_pool *p = a->p;
  unsigned seen = 0;
  for (;;) {
    pthread_mutex_lock(&p->m);
    while (p->generation == seen && !p->quit)
      pthread_cond_wait(&p->go, &p->m);
    if (p->quit) {
      pthread_mutex_unlock(&p->m);
      return NULL;
    }
    seen = p->generation;
    pthread_mutex_unlock(&p->m);
    encode_batch(&p->w[a->k]);
    pthread_mutex_lock(&p->m);
    if (--p->running == 0)
      pthread_cond_signal(&p->done);
    pthread_mutex_unlock(&p->m);
  }
}

static gf_status write_field_exr(const char *path, const gf_field_info *h, row_fn rows, void *user,
                                 const gf_field_write_options *opt, gf_error *err) {
  gf_field_write_options o = {0};
  if (opt)
    o = *opt;
  const exr_compression_t comp = exr_compression_of(o.compression);
  const uint32_t S = h->samples;
  gf_atomic_file *af = NULL;
  FILE *fp = NULL;
  gf_status s = gf_atomic_open(path, &af, &fp, err);
  if (s != GF_OK)
    return s;
  exr_io io;
  memset(&io, 0, sizeof io);
  fflush(fp);
  io.fd = fileno(fp);
  struct stat st;
  io.direct = fstat(io.fd, &st) == 0 && S_ISREG(st.st_mode) && lseek(io.fd, 0, SEEK_CUR) == 0;

  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = &io;
  init.write_fn = io_write;
  init.error_handler_fn = on_exr_error;
  init.max_image_width = 6 * GF_FIELD_MAX_N * GF_FIELD_MAX_N;
  init.max_image_height = 6 * GF_FIELD_MAX_N * GF_FIELD_MAX_N;
  exr_context_t ctx = NULL;
  exr_result_t rv = exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init);
  int part = 0;
  char hash[17];
  snprintf(hash, sizeof hash, "%016llx", (unsigned long long)h->gimage_hash);
  char software[64];
  snprintf(software, sizeof software, "gf-field %s", gf_version());
  exr_attr_v3f_t bmin, bmax;
  exr_attr_box2i_t dw;
  for (int k = 0; k < 3; k++) {
    bmin.arr[k] = h->box_min[k];
    bmax.arr[k] = h->box_max[k];
  }
  dw.min.x = 0;
  dw.min.y = (int32_t)h->row_begin;
  dw.max.x = (int32_t)S - 1;
  dw.max.y = (int32_t)h->row_end - 1;
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_initialize_required_attr_simple(ctx, part, (int32_t)S, (int32_t)S, comp);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_set_data_window(ctx, part, &dw);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_add_channel(ctx, part, "U", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_add_channel(ctx, part, "V", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
  if (rv == EXR_ERR_SUCCESS && (comp == EXR_COMPRESSION_ZIP || comp == EXR_COMPRESSION_ZIPS))
    rv = exr_set_zip_compression_level(ctx, part, ZIP_LEVEL);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfFieldVersion", GF_FIELD_FORMAT_VERSION);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfFieldN", (int32_t)h->n);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_v3f(ctx, part, "gfBoxMin", &bmin);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_v3f(ctx, part, "gfBoxMax", &bmax);
  if (rv == EXR_ERR_SUCCESS) {
    exr_attr_v3d_t org = {{{h->origin[0], h->origin[1], h->origin[2]}}};
    rv = exr_attr_set_v3d(ctx, part, "gfOrigin", &org);
  }
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_int(ctx, part, "gfGimageSize", (int32_t)h->gimage_size);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_string(ctx, part, "gfGimageHash", hash);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_attr_set_string(ctx, part, "gfSoftware", software);
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_write_header(ctx);
  int32_t lines = 0;
  if (rv == EXR_ERR_SUCCESS)
    rv = exr_get_scanlines_per_chunk(ctx, part, &lines);
  if (rv != EXR_ERR_SUCCESS) {
    s = exr_fail(err, io.failed ? GF_ERR_IO : GF_ERR_INTERNAL, path, &io, rv,
                 "cannot write the header");
    goto fail;
  }

  write_job j;
  memset(&j, 0, sizeof j);
  j.ctx = ctx;
  j.h = h;
  j.rows = rows;
  j.user = user;
  j.lines = (uint32_t)lines;
  j.comp = comp;
  j.chunks = (h->row_end - h->row_begin + j.lines - 1) / j.lines;
  atomic_init(&j.failed, 0);
  pthread_mutex_init(&j.lock, NULL);
  int threads = o.threads > 0 ? o.threads : online_cores();
  if (threads > MAX_THREADS)
    threads = MAX_THREADS;
  if ((uint32_t)threads > j.chunks)
    threads = (int)j.chunks;
  const uint32_t batch = (uint32_t)threads * 8;
  j.slots = calloc(batch, sizeof *j.slots);
  write_worker w[MAX_THREADS];
  memset(w, 0, sizeof w);
  int workers_ok = j.slots != NULL;
  for (int k = 0; k < threads; k++) {
    w[k].j = &j;
    w[k].index = k;
    w[k].buf = malloc((size_t)j.lines * S * 2 * sizeof(float));
    workers_ok = workers_ok && w[k].buf;
  }
  write_pool pool;
  memset(&pool, 0, sizeof pool);
  pool.j = &j;
  pool.w = w;
  pool.threads = threads;
  pthread_mutex_init(&pool.m, NULL);
  pthread_cond_init(&pool.go, NULL);
  pthread_cond_init(&pool.done, NULL);
  pthread_t th[MAX_THREADS];
  pool_arg args[MAX_THREADS];
  int started = 0;
  if (workers_ok)
    for (int k = 1; k < threads; k++) {
      args[k].p = &pool;
      args[k].k = k;
      if (pthread_create(&th[k], NULL, pool_thread, &args[k]) != 0)
        break;
      started++;
    }
  if (!workers_ok) {
    s = gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory for the writer", path);
  } else {
    for (uint32_t b = 0; b < j.chunks && s == GF_OK; b += batch) {
      j.batch_begin = b;
      j.batch_end = b + batch < j.chunks ? b + batch : j.chunks;
      memset(j.slots, 0, batch * sizeof *j.slots);
      atomic_store(&j.next, b);
      pthread_mutex_lock(&pool.m);
      pool.running = started;
      pool.generation++;
      pthread_cond_broadcast(&pool.go);
      pthread_mutex_unlock(&pool.m);
      encode_batch(&w[0]);
      pthread_mutex_lock(&pool.m);
      while (pool.running > 0)
        pthread_cond_wait(&pool.done, &pool.m);
      pthread_mutex_unlock(&pool.m);
      if (atomic_load(&j.failed)) {
        s = j.err.status ? j.err.status : GF_ERR_INTERNAL;
        if (err) {
          *err = j.err;
          gf_error_prefix(err, path);
        }
      }
      for (uint32_t k = j.batch_begin; k < j.batch_end; k++) {
        chunk_slot *slot = &j.slots[k - j.batch_begin];
        if (s == GF_OK && !slot->ready)
          s = gf_error_set(err, GF_ERR_INTERNAL, "%s: chunk %u was not encoded", path, k);
        if (s == GF_OK) {
          rv = exr_write_scanline_chunk(ctx, part, (int)(h->row_begin + k * j.lines), slot->data,
                                        slot->bytes);
          if (rv != EXR_ERR_SUCCESS)
            s = exr_fail(err, io.failed ? GF_ERR_IO : GF_ERR_INTERNAL, path, &io, rv,
                         "cannot write");
        }
        free(slot->data);
        slot->data = NULL;
      }
    }
  }
  pthread_mutex_lock(&pool.m);
  pool.quit = 1;
  pthread_cond_broadcast(&pool.go);
  pthread_mutex_unlock(&pool.m);
  for (int k = 1; k <= started; k++)
    pthread_join(th[k], NULL);
  for (int k = 0; k < threads; k++) {
    if (w[k].init)
      exr_encoding_destroy(ctx, &w[k].enc);
    free(w[k].buf);
  }
  free(j.slots);
  pthread_mutex_destroy(&j.lock);
  pthread_mutex_destroy(&pool.m);
  pthread_cond_destroy(&pool.go);
  pthread_cond_destroy(&pool.done);
  if (s != GF_OK)
    goto fail;
  rv = exr_finish(&ctx);
  ctx = NULL;
  if (rv != EXR_ERR_SUCCESS) {
    s = exr_fail(err, io.failed ? GF_ERR_IO : GF_ERR_INTERNAL, path, &io, rv, "cannot finish");
    goto fail;
  }
  if (!io.direct && io.len && fwrite(io.buf, 1, io.len, fp) != io.len) {
    s = gf_error_set(err, GF_ERR_IO, "%s: write failed: %s", path, strerror(errno));
    goto fail;
  }
  free(io.buf);
  return gf_atomic_commit(af, err);
fail:
  if (ctx)
    exr_finish(&ctx);
  free(io.buf);
  gf_atomic_abort(af);
  return s;
}

static const float *table_rows(void *user, int worker, uint32_t y, uint32_t count, float *buf,
                               gf_error *err) {
  (void)worker, (void)count, (void)buf, (void)err;
  const gf_field *f = user;
  return f->uv + 2 * (size_t)(y - f->row_begin) * f->samples;
}

gf_status gf_field_write(const char *path, const gf_field *f, const gf_field_write_options *options,
                         gf_error *err) {
  if (!f || !f->uv || f->n < GF_FIELD_MIN_N || f->n > GF_FIELD_MAX_N ||
      f->samples != 6 * f->n * f->n || f->row_begin >= f->row_end || f->row_end > f->samples)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: not a valid field to write", path);
  gf_field_info h;
  memset(&h, 0, sizeof h);
  h.version = GF_FIELD_FORMAT_VERSION;
  h.n = f->n;
  h.samples = f->samples;
  h.row_begin = f->row_begin;
  h.row_end = f->row_end;
  memcpy(h.box_min, f->box_min, sizeof h.box_min);
  memcpy(h.box_max, f->box_max, sizeof h.box_max);
  memcpy(h.origin, f->origin, sizeof h.origin);
  h.gimage_size = f->gimage_size;
  h.gimage_hash = f->gimage_hash;
  return write_field_exr(path, &h, table_rows, (void *)f, options, err);
}

/* ---- Merging bands --------------------------------------------------------- */

typedef struct merge_ctx {
  field_reader **bands; /* sorted by row_begin (the readers stay put: their
                           contexts point into them) */
  size_t count;
  reader_pipe *pipes; /* [worker][band] */
  float **scratch;    /* per worker: one chunk of the widest band */
} merge_ctx;

static const float *merge_rows(void *user, int worker, uint32_t y, uint32_t count, float *buf,
                               gf_error *err) {
  merge_ctx *m = user;
  const uint32_t S = m->bands[0]->info.samples;
  for (size_t b = 0; b < m->count; b++) {
    field_reader *r = m->bands[b];
    uint32_t lo = y > r->info.row_begin ? y : r->info.row_begin;
    uint32_t hi = y + count < r->info.row_end ? y + count : r->info.row_end;
    if (lo >= hi)
      continue;
    float *dst = buf + 2 * (size_t)(lo - y) * S;
    if (reader_rows(r, &m->pipes[(size_t)worker * m->count + b], lo, hi - lo, dst,
                    m->scratch[worker], err) != GF_OK ||
        check_rows(r->path, &r->info, lo, hi - lo, dst, err) != GF_OK)
      return NULL;
  }
  return buf;
}

static int cmp_band(const void *a, const void *b) {
  const field_reader *x = *(field_reader *const *)a, *y = *(field_reader *const *)b;
  if (x->info.row_begin != y->info.row_begin)
    return x->info.row_begin < y->info.row_begin ? -1 : 1;
  if (x->info.row_end != y->info.row_end)
    return x->info.row_end > y->info.row_end ? -1 : 1; /* the wider first */
  return x < y ? -1 : x > y; /* the operands' order: the messages are deterministic */
}

gf_status gf_field_merge(const char *const *paths, size_t count, const char *path,
                         const gf_field_write_options *options, gf_error *err) {
  if (count == 0)
    return gf_error_set(err, GF_ERR_ARGUMENT, "no band files to merge");
  if (count > 65536)
    return gf_error_set(err, GF_ERR_LIMIT, "more than 65536 bands");
  field_reader *bands = calloc(count, sizeof *bands);
  field_reader **sorted = calloc(count, sizeof *sorted);
  if (!bands || !sorted) {
    free(bands);
    free(sorted);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  }
  gf_status s = GF_OK;
  size_t opened = 0;
  for (; opened < count; opened++) {
    s = reader_open(paths[opened], &bands[opened], err);
    if (s != GF_OK)
      break;
  }
  if (s == GF_OK) {
    /* Every band must come from the same build: one line naming the first
     * property that differs. */
    const gf_field_info *a = &bands[0].info;
    for (size_t b = 1; b < count && s == GF_OK; b++) {
      const gf_field_info *c = &bands[b].info;
      const char *what = NULL;
      if (c->n != a->n)
        s = gf_error_set(err, GF_ERR_INVALID,
                         "%s: not a band of the same field as %s: n = %u, not %u", paths[b],
                         paths[0], c->n, a->n);
      else if (c->gimage_size != a->gimage_size || c->gimage_hash != a->gimage_hash)
        what = "built from another geometry image";
      else if (memcmp(c->box_min, a->box_min, sizeof a->box_min) ||
               memcmp(c->box_max, a->box_max, sizeof a->box_max))
        what = "another box";
      else if (memcmp(c->origin, a->origin, sizeof a->origin))
        what = "another origin";
      if (what)
        s = gf_error_set(err, GF_ERR_INVALID, "%s: not a band of the same field as %s: %s",
                         paths[b], paths[0], what);
    }
  }
  if (s == GF_OK) {
    for (size_t b = 0; b < count; b++)
      sorted[b] = &bands[b];
    qsort(sorted, count, sizeof *sorted, cmp_band);
    /* In row order, each band must start where the one before it ended: a
     * gap is a missing band, the same rows twice a duplicate (the same band
     * given twice, or two runs of one task), any other overlap bands of
     * different splits. */
    uint32_t at = 0;
    const field_reader *prev = NULL;
    for (size_t b = 0; b < count && s == GF_OK; b++) {
      const gf_field_info *c = &sorted[b]->info;
      if (c->row_begin > at)
        s = gf_error_set(err, GF_ERR_INVALID, "rows %u:%u are in no band (a band is missing)", at,
                         c->row_begin);
      else if (prev && c->row_begin == prev->info.row_begin && c->row_end == prev->info.row_end)
        s = gf_error_set(err, GF_ERR_INVALID, "%s: rows %u:%u again, as in %s (a duplicate band)",
                         sorted[b]->path, c->row_begin, c->row_end, prev->path);
      else if (c->row_begin < at)
        s = gf_error_set(err, GF_ERR_INVALID, "%s: rows %u:%u overlap %s (rows %u:%u)",
                         sorted[b]->path, c->row_begin, c->row_end, prev->path,
                         prev->info.row_begin, prev->info.row_end);
      if (c->row_end > at) {
        at = c->row_end;
        prev = sorted[b];
      }
    }
    if (s == GF_OK && at != bands[0].info.samples)
      s = gf_error_set(err, GF_ERR_INVALID, "rows %u:%u are in no band (a band is missing)", at,
                       bands[0].info.samples);
  }
  if (s == GF_OK) {
    gf_field_write_options o = {0};
    if (options)
      o = *options;
    int threads = o.threads > 0 ? o.threads : online_cores();
    if (threads > MAX_THREADS)
      threads = MAX_THREADS;
    o.threads = threads;
    merge_ctx m;
    m.bands = sorted;
    m.count = count;
    m.pipes = calloc((size_t)threads * count, sizeof *m.pipes);
    m.scratch = calloc((size_t)threads, sizeof *m.scratch);
    int lines = 1;
    for (size_t b = 0; b < count; b++)
      if (bands[b].lines > lines)
        lines = bands[b].lines;
    int ok = m.pipes && m.scratch;
    for (int k = 0; ok && k < threads; k++) {
      m.scratch[k] = malloc((size_t)lines * bands[0].info.samples * 2 * sizeof(float));
      ok = m.scratch[k] != NULL;
    }
    if (!ok) {
      s = gf_error_set(err, GF_ERR_NOMEM, "out of memory");
    } else {
      gf_field_info h = bands[0].info;
      h.row_begin = 0;
      h.row_end = h.samples;
      h.version = GF_FIELD_FORMAT_VERSION;
      s = write_field_exr(path, &h, merge_rows, &m, &o, err);
    }
    for (int k = 0; m.pipes && k < threads; k++)
      for (size_t b = 0; b < count; b++)
        reader_pipe_free(sorted[b], &m.pipes[(size_t)k * count + b]);
    for (int k = 0; m.scratch && k < threads; k++)
      free(m.scratch[k]);
    free(m.pipes);
    free(m.scratch);
  }
  for (size_t b = 0; b < opened && b < count; b++)
    reader_close(&bands[b]);
  free(bands);
  free(sorted);
  return s;
}
