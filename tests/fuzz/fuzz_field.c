/* libFuzzer target: the geometry-field EXR reader (header and table) on
 * arbitrary bytes. The reader takes a path, so the input goes through an
 * in-memory file (memfd), which costs no disk. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* memfd_create */
#endif
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <sys/mman.h>
#include <unistd.h>

#include "gf/field.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static int fd = -1;
  static char path[64];
  if (fd < 0) {
    fd = memfd_create("gf-fuzz-field", 0);
    if (fd < 0)
      return 0;
    snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
  }
  if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != (ssize_t)size)
    return 0;
  gf_field_info info;
  gf_error err;
  if (gf_field_read_info(path, &info, &err) == GF_OK) {
    gf_field_read_options o = {0};
    o.max_bytes = (size_t)64 << 20;
    o.threads = 1; /* one thread: a pool per input would cost most of the time */
    gf_field *f = NULL;
    gf_field_read(path, &o, &f, &err);
    gf_field_free(f);
  }
  return 0;
}
