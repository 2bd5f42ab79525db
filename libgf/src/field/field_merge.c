/* Merging band files of one field into the whole table (gf-field --merge):
 * every band must come from the same build, and together they must cover
 * every row exactly once. */
#include <stdlib.h>
#include <string.h>

#include "field_internal.h"

typedef struct merge_ctx {
  field_reader **bands; /* sorted by row_begin (the readers stay put: their
                           contexts point into them) */
  size_t count;
  reader_pipe *pipes; /* [worker][band] */
  float **scratch;    /* per worker: one chunk of the widest band */
} merge_ctx;

static const float *merge_rows(void *user, unsigned worker, uint32_t y, uint32_t count, float *buf,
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
    if (field_reader_rows(r, &m->pipes[(size_t)worker * m->count + b], lo, hi - lo, dst,
                          m->scratch[worker], err) != GF_OK ||
        field_check_rows(r->path, &r->info, lo, hi - lo, dst, err) != GF_OK)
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
    s = field_reader_open(paths[opened], &bands[opened], err);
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
    const unsigned threads = field_threads(o.threads);
    o.threads = (int)threads;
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
    for (unsigned k = 0; ok && k < threads; k++) {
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
      s = field_write_exr(path, &h, merge_rows, &m, &o, err);
    }
    for (unsigned k = 0; m.pipes && k < threads; k++)
      for (size_t b = 0; b < count; b++)
        field_reader_pipe_free(sorted[b], &m.pipes[(size_t)k * count + b]);
    for (unsigned k = 0; m.scratch && k < threads; k++)
      free(m.scratch[k]);
    free(m.pipes);
    free(m.scratch);
  }
  for (size_t b = 0; b < opened && b < count; b++)
    field_reader_close(&bands[b]);
  free(bands);
  free(sorted);
  return s;
}
