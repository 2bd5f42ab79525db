/* The one OpenEXR wrapper of libgf (OpenEXRCore, the C API), shared by the
 * geometry image (gimage/gimage_io.c) and the geometry field
 * (field/field_*.c): our own streams, so that every byte read is bounded by
 * a size we know and every byte written goes where gf/io.h's atomic files
 * want it; the capture of OpenEXR's messages into the stream (its callback
 * has no room for ours); and the header and chunk helpers both formats use. */
#ifndef GF_COMMON_EXR_IO_H
#define GF_COMMON_EXR_IO_H

#include <stddef.h>
#include <stdint.h>

#include <openexr.h>

/* A stream reads from memory or a descriptor, or writes to a descriptor
 * (pwrite at OpenEXR's offsets) or to memory. Zero it, then call one of the
 * gf_exr_stream_* setups. */
typedef struct gf_exr_stream {
  int fd;                    /* the descriptor, or -1 */
  int direct;                /* writing: pwrite to fd; else gather in buf */
  const unsigned char *data; /* reading from memory */
  uint64_t size;             /* reading: the bytes there are */
  unsigned char *buf;        /* writing to memory: len bytes written, cap allocated */
  size_t len, cap;
  int failed;    /* writing: the errno of a failed write (ENOMEM for memory) */
  char msg[512]; /* OpenEXR's last message on this stream's context */
} gf_exr_stream;

void gf_exr_stream_memory_in(gf_exr_stream *s, const void *data, size_t size);
void gf_exr_stream_fd_in(gf_exr_stream *s, int fd, uint64_t size);
/* fd < 0, or a descriptor that is not a regular file at offset 0 (a pipe):
 * the bytes gather in memory, for the caller to write out. */
void gf_exr_stream_out(gf_exr_stream *s, int fd);
/* Frees what writing to memory gathered. */
void gf_exr_stream_free(gf_exr_stream *s);

/* exr_start_read over the stream, with the image (and tile) sides bounded
 * (0: OpenEXR's default) and no chunk-table reconstruction. OpenEXR reports
 * some invalid header values (a compression code it does not know) and goes
 * on with a default: such a header is corrupt, EXR_ERR_INVALID_ATTR, and
 * *ctx is finished. */
exr_result_t gf_exr_start_read(exr_context_t *ctx, const char *name, gf_exr_stream *s,
                               int max_image, int max_tile);
/* exr_start_write (EXR_WRITE_FILE_DIRECTLY) over the stream. */
exr_result_t gf_exr_start_write(exr_context_t *ctx, const char *name, gf_exr_stream *s,
                                int max_image);

/* OpenEXR's message for a failure: the one it reported, else rv's default. */
const char *gf_exr_why(const gf_exr_stream *s, exr_result_t rv);

/* Both formats store exact values: only the lossless compressions. */
int gf_exr_lossless(exr_compression_t c);
/* "none", "rle", ... as exrheader names them; "unknown" for other codes. */
const char *gf_exr_compression_name(int c);

/* ---- Header attributes of part 0 (reading) / `part` (writing) ------------ */

/* A 16-digit lowercase hexadecimal string attribute: 1 and *v set; 0 when
 * absent or not a string of 16 characters; -1 when one is not a hex digit. */
int gf_exr_get_hex64(exr_context_t ctx, const char *name, uint64_t *v);
exr_result_t gf_exr_set_hex64(exr_context_t ctx, int part, const char *name, uint64_t v);
/* A v3d attribute: 1 and v set; 0 when absent; -1 when of another type. */
int gf_exr_get_v3d(exr_context_t ctx, const char *name, double v[3]);
exr_result_t gf_exr_set_v3d(exr_context_t ctx, int part, const char *name, const double v[3]);
exr_result_t gf_exr_set_v3f(exr_context_t ctx, int part, const char *name, const float v[3]);

/* ---- Chunks ----------------------------------------------------------------- */

/* Points a decoding or encoding channel at float pixels `pixel` bytes apart
 * in rows `line` bytes apart (ptr: decode_to_ptr or encode_from_ptr). */
void gf_exr_channel_floats(exr_coding_channel_info_t *cc, int decoding, void *ptr, int32_t pixel,
                           int32_t line);

#endif
