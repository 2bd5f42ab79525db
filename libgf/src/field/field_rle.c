/* OpenEXR's RLE compression of a field chunk, done here instead of through
 * OpenEXRCore's pipeline (field_write.c, field_read.c): the same bytes, in
 * one pass over the table's rows without the pipeline's copies.
 *
 * A chunk of L scanlines of the table is packed as OpenEXR packs it: each
 * line's channel U (S little-endian floats), then V. The packed bytes are
 * split into the even-indexed bytes followed by the odd-indexed ones, each
 * byte but the first replaced by its difference from the one before plus 128
 * (mod 256), and the result run-length coded: a byte c >= 0 followed by one
 * byte b means c + 1 copies of b (runs of 3 to 128), a byte -c < 0 means the
 * c (1 to 127) literal bytes that follow. Where that is not shorter than the
 * packed bytes, the chunk stores the packed bytes themselves. This is
 * OpenEXRCore 3.1's internal_exr_apply_rle and internal_exr_undo_rle step for
 * step; tests/test_field_rle.c compares both ways with OpenEXRCore's on
 * fields and on crafted data. */
#include <stdint.h>
#include <string.h>

#include "field_internal.h"

enum { MIN_RUN = 3, MAX_RUN = 127 };

/* Packs, splits and predicts lines * S (u, v) pairs into t (8 S lines bytes). */
static void split_predict(const float *rows, uint32_t lines, uint32_t S, uint8_t *t) {
  const size_t n = (size_t)8 * S * lines, half = n / 2;
  uint8_t *t1 = t, *t2 = t + half;
  size_t k = 0;
  for (uint32_t y = 0; y < lines; y++) {
    const float *row = rows + 2 * (size_t)y * S;
    for (int ch = 0; ch < 2; ch++)
      for (uint32_t j = 0; j < S; j++, k += 2) {
        uint32_t x;
        memcpy(&x, &row[2 * (size_t)j + (size_t)ch], 4);
        t1[k] = (uint8_t)x;
        t1[k + 1] = (uint8_t)(x >> 16);
        t2[k] = (uint8_t)(x >> 8);
        t2[k + 1] = (uint8_t)(x >> 24);
      }
  }
  /* The predictor, from the end so that it runs in place. */
  for (size_t i = n - 1; i > 0; i--)
    t[i] = (uint8_t)(t[i] - t[i - 1] + 128);
}

/* The first position p in [from, end - 2) with t[p] == t[p+1] == t[p+2], or
 * end if none (a literal run extends to it). */
static inline size_t next_triple(const uint8_t *t, size_t from, size_t end) {
  size_t p = from;
  while (p + 10 <= end) {
    uint64_t a, b, c;
    memcpy(&a, t + p, 8);
    memcpy(&b, t + p + 1, 8);
    memcpy(&c, t + p + 2, 8);
    const uint64_t v = (a ^ b) | (b ^ c);
    /* The lowest zero byte of v is exact (the borrow only spoils bytes
     * above a zero one). */
    const uint64_t z = (v - 0x0101010101010101ull) & ~v & 0x8080808080808080ull;
    if (z)
      return p + (size_t)(__builtin_ctzll(z) >> 3);
    p += 8;
  }
  for (; p + 2 < end; p++)
    if (t[p] == t[p + 1] && t[p + 1] == t[p + 2])
      return p;
  return end;
}

/* OpenEXR's run-length coder over t[0, n) into out (at least n + n / 127 + 2
 * bytes); returns the coded size. */
static size_t rle_code(const uint8_t *t, size_t n, uint8_t *out) {
  size_t s = 0, o = 0;
  while (s < n) {
    /* A run: bytes equal to t[s] after it, at most MAX_RUN. */
    size_t r = s + 1;
    while (r < n && t[r] == t[s] && r - s <= MAX_RUN)
      r++;
    const size_t count = r - s - 1; /* equal bytes after the first, at most 127 */
    if (count >= MIN_RUN - 1) {
      out[o++] = (uint8_t)count;
      out[o++] = t[s];
      s = r;
      continue;
    }
    /* Literals: up to the next run of three, at most MAX_RUN bytes. The
     * first count + 1 bytes are in (they hold no run of three); the search
     * stops where the literal would be full. */
    size_t lit_end = next_triple(t, r, n < s + MAX_RUN + 2 ? n : s + MAX_RUN + 2);
    if (lit_end - s > MAX_RUN)
      lit_end = s + MAX_RUN;
    const size_t c = lit_end - s;
    out[o++] = (uint8_t)(-(int)c);
    memcpy(out + o, t + s, c);
    o += c;
    s = lit_end;
  }
  return o;
}

size_t field_rle_bound(uint32_t lines, uint32_t S) {
  const size_t n = (size_t)8 * S * lines;
  return n + n / 64 + 16;
}

const uint8_t *field_rle_encode(const float *rows, uint32_t lines, uint32_t S, uint8_t *scratch,
                                uint8_t *out, size_t *bytes) {
  const size_t n = (size_t)8 * S * lines;
  split_predict(rows, lines, S, scratch);
  const size_t o = rle_code(scratch, n, out);
  if (o < n) {
    *bytes = o;
    return out;
  }
  /* Not shorter: the packed bytes themselves. */
  size_t k = 0;
  for (uint32_t y = 0; y < lines; y++) {
    const float *row = rows + 2 * (size_t)y * S;
    for (int ch = 0; ch < 2; ch++)
      for (uint32_t j = 0; j < S; j++, k += 4) {
        uint32_t x;
        memcpy(&x, &row[2 * (size_t)j + (size_t)ch], 4);
        out[k] = (uint8_t)x;
        out[k + 1] = (uint8_t)(x >> 8);
        out[k + 2] = (uint8_t)(x >> 16);
        out[k + 3] = (uint8_t)(x >> 24);
      }
  }
  *bytes = n;
  return out;
}

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* t[k] = t[k - 1] + t[k] - 128 for k >= 1 (mod 256): a prefix sum, 16 bytes
 * at a time where SSE2 is there. */
static void unpredict(uint8_t *t, size_t n) {
  size_t k = 1;
#if defined(__SSE2__)
  const __m128i bias = _mm_set1_epi8((char)0x80);
  __m128i carry = _mm_set1_epi8((char)t[0]);
  for (; k + 16 <= n; k += 16) {
    __m128i x = _mm_xor_si128(_mm_loadu_si128((const __m128i *)(t + k)), bias);
    x = _mm_add_epi8(x, _mm_slli_si128(x, 1));
    x = _mm_add_epi8(x, _mm_slli_si128(x, 2));
    x = _mm_add_epi8(x, _mm_slli_si128(x, 4));
    x = _mm_add_epi8(x, _mm_slli_si128(x, 8));
    x = _mm_add_epi8(x, carry);
    _mm_storeu_si128((__m128i *)(t + k), x);
    carry = _mm_set1_epi8((char)t[k + 15]);
  }
#endif
  for (; k < n; k++)
    t[k] = (uint8_t)(t[k - 1] + t[k] - 128);
}

/* out[2i] = a[i], out[2i + 1] = b[i] for i < m. */
static void interleave(const uint8_t *a, const uint8_t *b, size_t m, uint8_t *out) {
  size_t i = 0;
#if defined(__SSE2__)
  for (; i + 16 <= m; i += 16) {
    const __m128i x = _mm_loadu_si128((const __m128i *)(a + i));
    const __m128i y = _mm_loadu_si128((const __m128i *)(b + i));
    _mm_storeu_si128((__m128i *)(out + 2 * i), _mm_unpacklo_epi8(x, y));
    _mm_storeu_si128((__m128i *)(out + 2 * i + 16), _mm_unpackhi_epi8(x, y));
  }
#endif
  for (; i < m; i++) {
    out[2 * i] = a[i];
    out[2 * i + 1] = b[i];
  }
}

/* Unpacks n = 8 S lines bytes of packed scanlines into (u, v) rows. */
static void unpack(const uint8_t *p, uint32_t lines, uint32_t S, float *rows) {
  for (uint32_t y = 0; y < lines; y++) {
    float *row = rows + 2 * (size_t)y * S;
    const uint8_t *q = p + (size_t)8 * S * y;
    const uint8_t *qu = q, *qv = q + 4 * (size_t)S;
    uint32_t j = 0;
#if defined(__SSE2__) && defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    for (; j + 4 <= S; j += 4) {
      const __m128 u = _mm_loadu_ps((const float *)(const void *)(qu + 4 * (size_t)j));
      const __m128 v = _mm_loadu_ps((const float *)(const void *)(qv + 4 * (size_t)j));
      _mm_storeu_ps(row + 2 * (size_t)j, _mm_unpacklo_ps(u, v));
      _mm_storeu_ps(row + 2 * (size_t)j + 4, _mm_unpackhi_ps(u, v));
    }
#endif
    for (; j < S; j++)
      for (int ch = 0; ch < 2; ch++) {
        const uint8_t *b = (ch ? qv : qu) + 4 * (size_t)j;
        const uint32_t x = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
                           (uint32_t)b[3] << 24;
        memcpy(&row[2 * (size_t)j + (size_t)ch], &x, 4);
      }
  }
}

int field_rle_decode(const uint8_t *src, size_t packed, uint32_t lines, uint32_t S,
                     uint8_t *scratch, float *rows) {
  const size_t n = (size_t)8 * S * lines, half = n / 2;
  if (packed == n) { /* stored as is */
    unpack(src, lines, S, rows);
    return 1;
  }
  if (packed == 0 || packed > n)
    return 0;
  size_t i = 0, o = 0;
  while (i < packed) {
    const int8_t c = (int8_t)src[i++];
    if (c < 0) {
      const size_t count = (size_t)(-(int)c);
      if (i + count > packed || o + count > n)
        return 0;
      memcpy(scratch + o, src + i, count);
      i += count;
      o += count;
    } else {
      const size_t count = (size_t)c + 1;
      if (i + 1 > packed || o + count > n)
        return 0;
      memset(scratch + o, src[i++], count);
      o += count;
    }
  }
  if (o != n)
    return 0;
  unpredict(scratch, n);
  /* Even bytes first, then odd: interleaved again, the packed scanlines. */
  uint8_t *bytes = scratch + n;
  interleave(scratch, scratch + half, half, bytes);
  unpack(bytes, lines, S, rows);
  return 1;
}
