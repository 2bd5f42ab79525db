/* Atomic output files (gf/io.h).
 *
 * Preferred path: O_TMPFILE gives an inode with no name, so a writer killed
 * at any moment leaves nothing behind; on commit it gets a unique hidden name
 * with linkat() and is renamed over the destination at once. File systems
 * without O_TMPFILE get a named hidden temporary that the signal handler and
 * gf_atomic_abort remove. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* O_TMPFILE, linkat with AT_SYMLINK_FOLLOW */
#endif
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gf/io.h"

#define MAX_OPEN_TEMPS 64

struct gf_atomic_file {
  FILE *fp;
  int is_stdout;
  int unnamed; /* O_TMPFILE: no name until commit */
  char *dest;
  char *temp; /* named temporary path (fallback, or the link name at commit) */
  int slot;
};

/* Named temporaries still open, for the signal handler. Plain stores of
 * pointers to immutable strings keep the handler async-signal-safe. */
static char *volatile open_temps[MAX_OPEN_TEMPS];

static void register_temp(gf_atomic_file *f) {
  f->slot = -1;
  for (int i = 0; i < MAX_OPEN_TEMPS; i++)
    if (!open_temps[i]) {
      open_temps[i] = f->temp;
      f->slot = i;
      return;
    }
}

static void unregister_temp(gf_atomic_file *f) {
  if (f->slot >= 0)
    open_temps[f->slot] = NULL;
  f->slot = -1;
}

void gf_atomic_abort_all_signal_safe(void) {
  for (int i = 0; i < MAX_OPEN_TEMPS; i++) {
    char *p = open_temps[i];
    if (p)
      unlink(p);
  }
}

static char *dir_of(const char *path) {
  const char *slash = strrchr(path, '/');
  if (!slash)
    return strdup(".");
  if (slash == path)
    return strdup("/");
  size_t n = (size_t)(slash - path);
  char *d = malloc(n + 1);
  if (d) {
    memcpy(d, path, n);
    d[n] = 0;
  }
  return d;
}

static char *temp_name(const char *path) {
  const char *slash = strrchr(path, '/');
  const char *base = slash ? slash + 1 : path;
  size_t dlen = (size_t)(base - path);
  size_t n = strlen(path) + 32;
  char *t = malloc(n);
  if (!t)
    return NULL;
  snprintf(t, n, "%.*s.%s.tmp.XXXXXX", (int)dlen, path, base);
  return t;
}

gf_status gf_atomic_open(const char *path, gf_atomic_file **out, FILE **fp, gf_error *err) {
  *out = NULL;
  *fp = NULL;
  if (!path || !*path)
    return gf_error_set(err, GF_ERR_ARGUMENT, "empty output path");
  gf_atomic_file *f = calloc(1, sizeof *f);
  if (!f)
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", path);
  f->slot = -1;
  if (strcmp(path, "-") == 0) {
    f->is_stdout = 1;
    f->fp = stdout;
    *out = f;
    *fp = stdout;
    return GF_OK;
  }
  struct stat st;
  if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
    free(f);
    return gf_error_set(err, GF_ERR_IO, "%s: is a directory", path);
  }
  f->dest = strdup(path);
  if (!f->dest) {
    free(f);
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", path);
  }
  int fd = -1;
#ifdef O_TMPFILE
  char *dir = dir_of(path);
  if (dir) {
    fd = open(dir, O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666 & ~0u);
    free(dir);
  }
  if (fd >= 0) {
    /* O_TMPFILE ignores the umask's usual application through mode on some
     * kernels; set the conventional mode explicitly. */
    mode_t um = umask(0);
    umask(um);
    fchmod(fd, 0666 & ~um);
    f->unnamed = 1;
  }
#endif
  if (fd < 0) {
    f->temp = temp_name(path);
    if (!f->temp) {
      gf_atomic_abort(f);
      return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", path);
    }
    fd = mkstemp(f->temp);
    if (fd < 0) {
      int e = errno;
      free(f->temp);
      f->temp = NULL;
      gf_atomic_abort(f);
      return gf_error_set(err, GF_ERR_IO, "%s: cannot create a temporary file: %s", path,
                          strerror(e));
    }
    mode_t um = umask(0);
    umask(um);
    fchmod(fd, 0666 & ~um);
    register_temp(f);
  }
  f->fp = fdopen(fd, "wb");
  if (!f->fp) {
    int e = errno;
    close(fd);
    gf_atomic_abort(f);
    return gf_error_set(err, GF_ERR_IO, "%s: %s", path, strerror(e));
  }
  *out = f;
  *fp = f->fp;
  return GF_OK;
}

static void free_file(gf_atomic_file *f) {
  free(f->dest);
  free(f->temp);
  free(f);
}

void gf_atomic_abort(gf_atomic_file *f) {
  if (!f)
    return;
  if (f->is_stdout) {
    fflush(stdout);
    free_file(f);
    return;
  }
  if (f->fp)
    fclose(f->fp);
  if (f->temp) {
    unregister_temp(f);
    unlink(f->temp);
  }
  free_file(f);
}

gf_status gf_atomic_commit(gf_atomic_file *f, gf_error *err) {
  if (!f)
    return gf_error_set(err, GF_ERR_ARGUMENT, "no file to commit");
  if (f->is_stdout) {
    int bad = fflush(stdout) != 0 || ferror(stdout);
    free_file(f);
    if (bad)
      return gf_error_set(err, GF_ERR_IO, "standard output: write error");
    return GF_OK;
  }
  const char *dest = f->dest;
  int bad = fflush(f->fp) != 0 || ferror(f->fp);
  int e = bad ? errno : 0;
  if (!bad && fsync(fileno(f->fp)) != 0 && errno != EINVAL && errno != EROFS) {
    bad = 1;
    e = errno;
  }
  if (bad) {
    gf_error_set(err, GF_ERR_IO, "%s: write failed: %s", dest, strerror(e ? e : EIO));
    gf_atomic_abort(f);
    return GF_ERR_IO;
  }
  if (f->unnamed) {
    char proc[64];
    snprintf(proc, sizeof proc, "/proc/self/fd/%d", fileno(f->fp));
    /* A unique name beside the destination, then rename: rename replaces
     * an existing destination atomically, linkat would not. */
    for (int attempt = 0; attempt < 100; attempt++) {
      free(f->temp);
      f->temp = temp_name(dest);
      if (!f->temp)
        break;
      size_t len = strlen(f->temp);
      static const char hex[] = "0123456789abcdef";
      uintptr_t seed =
          (uintptr_t)f ^ ((uintptr_t)getpid() << 16) ^ (uintptr_t)attempt * 2654435761u;
      for (int k = 0; k < 6; k++)
        f->temp[len - 6 + k] = hex[(seed >> (4 * k)) & 15];
      if (linkat(AT_FDCWD, proc, AT_FDCWD, f->temp, AT_SYMLINK_FOLLOW) == 0) {
        register_temp(f);
        break;
      }
      if (errno != EEXIST) {
        e = errno;
        free(f->temp);
        f->temp = NULL;
        break;
      }
    }
    if (!f->temp) {
      gf_error_set(err, GF_ERR_IO, "%s: cannot name the temporary file: %s", dest,
                   strerror(e ? e : EIO));
      gf_atomic_abort(f);
      return GF_ERR_IO;
    }
  }
  if (fclose(f->fp) != 0) {
    e = errno;
    f->fp = NULL;
    gf_error_set(err, GF_ERR_IO, "%s: write failed: %s", dest, strerror(e));
    gf_atomic_abort(f);
    return GF_ERR_IO;
  }
  f->fp = NULL;
  if (rename(f->temp, dest) != 0) {
    e = errno;
    gf_error_set(err, GF_ERR_IO, "%s: cannot rename the temporary file into place: %s", dest,
                 strerror(e));
    gf_atomic_abort(f);
    return GF_ERR_IO;
  }
  unregister_temp(f);
  free_file(f);
  return GF_OK;
}

gf_status gf_read_file(const char *path, size_t max_bytes, void **data, size_t *size,
                       gf_error *err) {
  *data = NULL;
  *size = 0;
  if (max_bytes == 0)
    max_bytes = (size_t)4 << 30;
  int is_stdin = strcmp(path, "-") == 0;
  const char *name = is_stdin ? "standard input" : path;
  FILE *fp = is_stdin ? stdin : fopen(path, "rb");
  if (!fp)
    return gf_error_set(err, GF_ERR_IO, "%s: %s", path, strerror(errno));
  size_t cap = 0, len = 0;
  char *buf = NULL;
  if (!is_stdin) {
    struct stat st;
    if (fstat(fileno(fp), &st) == 0) {
      if (S_ISDIR(st.st_mode)) {
        fclose(fp);
        return gf_error_set(err, GF_ERR_IO, "%s: is a directory", path);
      }
      if (S_ISREG(st.st_mode)) {
        if ((uint64_t)st.st_size > (uint64_t)max_bytes) {
          fclose(fp);
          return gf_error_set(err, GF_ERR_LIMIT, "%s: file of %lld bytes exceeds the limit of %zu",
                              path, (long long)st.st_size, max_bytes);
        }
        cap = (size_t)st.st_size + 1;
      }
    }
  }
  if (cap < 65536)
    cap = 65536;
  buf = malloc(cap);
  if (!buf) {
    if (!is_stdin)
      fclose(fp);
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", name);
  }
  for (;;) {
    if (len + 1 >= cap) {
      if (cap > max_bytes) {
        free(buf);
        if (!is_stdin)
          fclose(fp);
        return gf_error_set(err, GF_ERR_LIMIT, "%s: input exceeds the limit of %zu bytes", name,
                            max_bytes);
      }
      size_t ncap = cap * 2;
      char *nb = realloc(buf, ncap);
      if (!nb) {
        free(buf);
        if (!is_stdin)
          fclose(fp);
        return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory", name);
      }
      buf = nb;
      cap = ncap;
    }
    size_t got = fread(buf + len, 1, cap - 1 - len, fp);
    len += got;
    if (got == 0)
      break;
  }
  int bad = ferror(fp);
  if (!is_stdin)
    fclose(fp);
  if (bad) {
    free(buf);
    return gf_error_set(err, GF_ERR_IO, "%s: read error", name);
  }
  if (len > max_bytes) {
    free(buf);
    return gf_error_set(err, GF_ERR_LIMIT, "%s: input exceeds the limit of %zu bytes", name,
                        max_bytes);
  }
  buf[len] = 0;
  *data = buf;
  *size = len;
  return GF_OK;
}

void gf_free(void *p) {
  free(p);
}
