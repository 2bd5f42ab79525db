/* Reading geometry field files: our own descriptor (the size known, every
 * read bounded), chunks decoded on several threads, each with its own
 * pipeline, every entry checked. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include <assert.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "field_internal.h"
#include "gf/parallel.h"

void field_first_error_init(field_first_error *f) {
  atomic_init(&f->failed, 0);
  pthread_mutex_init(&f->lock, NULL);
  memset(&f->err, 0, sizeof f->err);
}

void field_first_error_record(field_first_error *f, const gf_error *e) {
  pthread_mutex_lock(&f->lock);
  if (!atomic_load(&f->failed))
    f->err = *e;
  atomic_store(&f->failed, 1);
  pthread_mutex_unlock(&f->lock);
}

void field_first_error_destroy(field_first_error *f) {
  pthread_mutex_destroy(&f->lock);
}

unsigned field_threads(int requested) {
  unsigned t = gf_parallel_workers(requested);
  return t > FIELD_MAX_THREADS ? FIELD_MAX_THREADS : t;
}

void field_reader_close(field_reader *r) {
  if (r->ctx)
    exr_finish(&r->ctx);
  if (r->io.fd >= 0)
    close(r->io.fd);
  r->ctx = NULL;
  r->io.fd = -1;
}

gf_status field_reader_open(const char *path, field_reader *r, gf_error *err) {
  memset(r, 0, sizeof *r);
  r->path = path;
  gf_status s = GF_OK;
  int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return gf_error_set(err, GF_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
  struct stat st;
  gf_exr_stream_fd_in(&r->io, fd, 0);
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    s = gf_error_set(err, GF_ERR_IO, "%s: not a regular file", path);
    goto fail;
  }
  r->io.size = (uint64_t)st.st_size;
  exr_result_t rv = gf_exr_start_read(&r->ctx, path, &r->io, FIELD_MAX_SIDE, 0);
  if (rv != EXR_ERR_SUCCESS) {
    s = gf_error_set(err, GF_ERR_FORMAT, "%s: not a readable OpenEXR file: %s", path,
                     gf_exr_why(&r->io, rv));
    r->ctx = NULL;
    goto fail;
  }
  s = field_header_read(r->ctx, path, &r->io, &r->info, err);
  if (s != GF_OK)
    goto fail;
  int32_t lines = 0;
  if (exr_get_scanlines_per_chunk(r->ctx, 0, &lines) != EXR_ERR_SUCCESS || lines < 1 ||
      lines > 256) {
    s = gf_error_set(err, GF_ERR_FORMAT, "%s: bad scanlines per chunk", path);
    goto fail;
  }
  r->lines = lines;
  return GF_OK;
fail:
  field_reader_close(r);
  return s;
}

void field_reader_pipe_free(field_reader *r, reader_pipe *p) {
  if (p->init)
    exr_decoding_destroy(r->ctx, &p->dec);
  p->init = 0;
  free(p->packed);
  free(p->rle);
  p->packed = p->rle = NULL;
  p->packed_cap = p->rle_cap = 0;
}

/* GF_FIELD_RLE_REFERENCE=1: RLE chunks through OpenEXRCore's pipeline too. */
static int rle_reference(void) {
  const char *v = getenv("GF_FIELD_RLE_REFERENCE");
  return v && v[0] == '1';
}

/* An RLE chunk by field_rle.c: read it whole, then decode it into out. */
static gf_status rle_chunk(field_reader *r, reader_pipe *p, const exr_chunk_info_t *ci,
                           uint32_t cy, float *out, gf_error *err) {
  const uint32_t S = r->info.samples, ch = (uint32_t)ci->height;
  const size_t n = (size_t)8 * S * ch;
  if (ci->packed_size == 0 || ci->packed_size > n || ci->unpacked_size != n)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: corrupt chunk at row %u: bad size", r->path, cy);
  if (p->packed_cap < ci->packed_size) {
    free(p->packed);
    p->packed = malloc(n);
    p->packed_cap = p->packed ? n : 0;
  }
  if (p->rle_cap < 2 * n) {
    free(p->rle);
    p->rle = malloc(2 * n);
    p->rle_cap = p->rle ? 2 * n : 0;
  }
  if (!p->packed || !p->rle)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  exr_result_t rv = exr_read_chunk(r->ctx, 0, ci, p->packed);
  if (rv != EXR_ERR_SUCCESS)
    return gf_error_set(err, GF_ERR_FORMAT, "%s: corrupt chunk at row %u: %s", r->path, cy,
                        gf_exr_why(&r->io, rv));
  if (!field_rle_decode(p->packed, (size_t)ci->packed_size, ch, S, p->rle, out))
    return gf_error_set(err, GF_ERR_FORMAT, "%s: corrupt chunk at row %u: %s", r->path, cy,
                        exr_get_default_error_message(EXR_ERR_CORRUPT_CHUNK));
  return GF_OK;
}

static gf_status chunk_fail(gf_error *err, const field_reader *r, exr_result_t rv,
                            const char *what) {
  return gf_error_set(err, GF_ERR_FORMAT, "%s: %s: %s", r->path, what, gf_exr_why(&r->io, rv));
}

gf_status field_reader_rows(field_reader *r, reader_pipe *p, uint32_t y0, uint32_t count,
                            float *dst, float *scratch, gf_error *err) {
  const uint32_t S = r->info.samples, L = (uint32_t)r->lines;
  const uint32_t first = r->info.row_begin;
  uint32_t y = y0;
  while (y < y0 + count) {
    uint32_t cy = first + (y - first) / L * L; /* the chunk's first row */
    exr_chunk_info_t ci;
    exr_result_t rv = exr_read_scanline_chunk_info(r->ctx, 0, (int)cy, &ci);
    if (rv != EXR_ERR_SUCCESS)
      return chunk_fail(err, r, rv, "bad chunk");
    if (ci.start_y != (int32_t)cy || ci.height < 1 || (uint32_t)ci.height > L ||
        ci.width != (int32_t)S)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: chunk at row %u has a bad size", r->path, cy);
    uint32_t ch = (uint32_t)ci.height;
    uint32_t lo = y, hi = cy + ch < y0 + count ? cy + ch : y0 + count;
    int whole = lo == cy && hi == cy + ch;
    float *out = whole ? dst + 2 * (size_t)(cy - y0) * S : scratch;
    if (ci.compression == EXR_COMPRESSION_RLE && !rle_reference()) {
      gf_status s = rle_chunk(r, p, &ci, cy, out, err);
      if (s != GF_OK)
        return s;
      if (!whole)
        memcpy(dst + 2 * (size_t)(lo - y0) * S, scratch + 2 * (size_t)(lo - cy) * S,
               (size_t)(hi - lo) * S * 2 * sizeof(float));
      y = hi;
      continue;
    }
    if (!p->init) {
      memset(&p->dec, 0, sizeof p->dec);
      rv = exr_decoding_initialize(r->ctx, 0, &ci, &p->dec);
      p->init = rv == EXR_ERR_SUCCESS;
    } else {
      rv = exr_decoding_update(r->ctx, 0, &ci, &p->dec);
    }
    if (rv != EXR_ERR_SUCCESS)
      return chunk_fail(err, r, rv, "cannot decode");
    for (int c = 0; c < p->dec.channel_count; c++) {
      exr_coding_channel_info_t *cc = &p->dec.channels[c];
      int v = cc->channel_name && strcmp(cc->channel_name, "V") == 0;
      gf_exr_channel_floats(cc, 1, out + v, 8, (int32_t)(8 * S));
    }
    rv = exr_decoding_choose_default_routines(r->ctx, 0, &p->dec);
    if (rv == EXR_ERR_SUCCESS)
      rv = exr_decoding_run(r->ctx, 0, &p->dec);
    if (rv != EXR_ERR_SUCCESS)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: corrupt chunk at row %u: %s", r->path, cy,
                          gf_exr_why(&r->io, rv));
    if (!whole)
      memcpy(dst + 2 * (size_t)(lo - y0) * S, scratch + 2 * (size_t)(lo - cy) * S,
             (size_t)(hi - lo) * S * 2 * sizeof(float));
    y = hi;
  }
  return GF_OK;
}

gf_status field_check_rows(const char *path, const gf_field_info *h, uint32_t y0, uint32_t count,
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
  gf_status s = field_reader_open(path, &r, err);
  if (s != GF_OK)
    return s;
  *info = r.info;
  field_reader_close(&r);
  return GF_OK;
}

typedef struct read_job {
  field_reader *r;
  gf_field *f;
  uint32_t chunk_rows;
  uint32_t chunks;
  atomic_uint next;
  field_first_error first;
} read_job;

/* One worker of the fan-out: chunks of rows until none is left. */
static void read_worker(void *ctx, unsigned worker) {
  (void)worker;
  read_job *j = ctx;
  const uint32_t S = j->f->samples;
  reader_pipe p = {0};
  float *scratch = malloc((size_t)j->r->lines * S * 2 * sizeof(float));
  gf_error e = {0};
  gf_status s = scratch ? GF_OK : gf_error_set(&e, GF_ERR_NOMEM, "out of memory");
  while (s == GF_OK && !atomic_load(&j->first.failed)) {
    uint32_t k = atomic_fetch_add(&j->next, 1u);
    if (k >= j->chunks)
      break;
    uint32_t y = j->f->row_begin + k * j->chunk_rows;
    uint32_t cnt = j->f->row_end - y < j->chunk_rows ? j->f->row_end - y : j->chunk_rows;
    float *dst = j->f->uv + 2 * (size_t)(y - j->f->row_begin) * S;
    s = field_reader_rows(j->r, &p, y, cnt, dst, scratch, &e);
    if (s == GF_OK)
      s = field_check_rows(j->r->path, &j->r->info, y, cnt, dst, &e);
  }
  if (s != GF_OK)
    field_first_error_record(&j->first, &e);
  field_reader_pipe_free(j->r, &p);
  free(scratch);
}

gf_status gf_field_read(const char *path, const gf_field_read_options *opt, gf_field **out,
                        gf_error *err) {
  *out = NULL;
  gf_field_read_options o = {0};
  if (opt)
    o = *opt;
  field_reader r;
  gf_status s = field_reader_open(path, &r, err);
  if (s != GF_OK)
    return s;
  gf_field *f = NULL;
  uint32_t rb = r.info.row_begin, re = r.info.row_end;
  if (o.row_begin || o.row_end) {
    if (o.row_begin >= o.row_end || o.row_begin < rb || o.row_end > re) {
      s = gf_error_set(err, GF_ERR_ARGUMENT, "%s: rows %u:%u are not within its rows %u:%u", path,
                       o.row_begin, o.row_end, rb, re);
      goto fail;
    }
    rb = o.row_begin;
    re = o.row_end;
  }
  size_t max_bytes = o.max_bytes ? o.max_bytes : FIELD_DEFAULT_MAX_BYTES;
  size_t bytes = gf_field_table_bytes(r.info.n, re - rb);
  if (bytes > max_bytes) {
    s = gf_error_set(err, GF_ERR_LIMIT,
                     "%s: rows %u:%u of the field (n = %u) need %.1f MB, above the limit of "
                     "%.1f MB: read fewer rows",
                     path, rb, re, r.info.n, bytes / 1e6, max_bytes / 1e6);
    goto fail;
  }
  f = calloc(1, sizeof *f);
  if (f)
    f->uv = field_table_alloc(bytes);
  if (!f || !f->uv) {
    s = gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory for %.1f MB", path, bytes / 1e6);
    goto fail;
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
  assert(j.chunks >= 1);
  atomic_init(&j.next, 0u);
  field_first_error_init(&j.first);
  unsigned threads = field_threads(o.threads);
  if (threads > j.chunks)
    threads = j.chunks;
  gf_parallel_run(threads, read_worker, &j);
  field_first_error_destroy(&j.first);
  if (atomic_load(&j.first.failed)) {
    if (err)
      *err = j.first.err;
    s = j.first.err.status ? j.first.err.status : GF_ERR_FORMAT;
    goto fail;
  }
  field_reader_close(&r);
  *out = f;
  return GF_OK;
fail:
  gf_field_free(f);
  field_reader_close(&r);
  return s;
}
