/* Atomic output files (gf/io.h).
 *
 * Preferred path (O_TMPFILE): the data goes to an inode with no name in the
 * destination's folder. On commit it is flushed, synced and named:
 *  - destination absent: linkat() names it the destination at once, so no
 *    other name ever exists;
 *  - destination present: linkat() can not replace a name, so the inode gets
 *    a hidden ".BASE.tmp.PID.XXXXXX" (PID the writer's process id) and is
 *    renamed over the destination by the very next system call.
 * A writer killed (even kill -9) before commit leaves nothing; killed between
 * that linkat() and rename() (two consecutive system calls, destination
 * present only) it leaves that one hidden temporary beside the intact
 * previous file.
 *
 * Fallback (a file system without O_TMPFILE): a hidden ".BASE.tmp.PID.XXXXXX"
 * from open to rename. gf_atomic_abort, a failed commit and
 * gf_atomic_abort_all_signal_safe (the commands' SIGINT/SIGTERM/SIGHUP/
 * SIGPIPE handler) remove it; only a writer killed without a chance to run
 * code (SIGKILL, a crash, power loss) leaves it.
 *
 * Either way a leftover carries its writer's PID, and the next
 * gf_atomic_open() of the same destination removes every ".BASE.tmp.PID.*"
 * beside it whose PID is no longer a live process (or is this process but
 * not one of its open temporaries). Temporaries of other destinations, of a
 * live PID, and those of older gf versions (".BASE.tmp.XXXXXX", no PID) are
 * left alone.
 *
 * Test hooks (read from the environment by every gf_atomic_open/commit;
 * used by tests/cmd_faults.sh and tests/test_atomic_file.c):
 *  GF_TEST_ATOMIC_KILL=STEP[:SIG] raises SIGKILL (or SIGTERM, SIGINT, SIGHUP
 *    for SIG = TERM, INT, HUP) at STEP, one of
 *      open    the temporary exists, nothing written;
 *      write   at commit, before the stdio buffer is flushed: the temporary
 *              holds all but the last buffered bytes;
 *      sync    the data is written and synced, not yet named;
 *      link    the data has a name: the hidden temporary (destination
 *              present, or the fallback) or the destination (direct link);
 *      rename  the destination holds the new data, before commit returns.
 *  GF_TEST_ATOMIC_NO_TMPFILE=1 forces the named-temporary fallback.
 */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* O_TMPFILE, linkat with AT_SYMLINK_FOLLOW */
#endif
#include <dirent.h>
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

/* The test hook GF_TEST_ATOMIC_KILL (see the top of the file). */
static void test_step(const char *step) {
  const char *h = getenv("GF_TEST_ATOMIC_KILL");
  size_t n = strlen(step);
  if (!h || strncmp(h, step, n) != 0 || (h[n] && h[n] != ':'))
    return;
  int sig = SIGKILL;
  if (h[n] == ':') {
    const char *s = h + n + 1;
    sig = !strcmp(s, "TERM") ? SIGTERM
          : !strcmp(s, "INT") ? SIGINT
          : !strcmp(s, "HUP") ? SIGHUP
                              : SIGKILL;
  }
  raise(sig);
}

static int force_named(void) {
  const char *h = getenv("GF_TEST_ATOMIC_NO_TMPFILE");
  return h && *h && strcmp(h, "0") != 0;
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

static const char *base_of(const char *path) {
  const char *slash = strrchr(path, '/');
  return slash ? slash + 1 : path;
}

/* "DIR/.BASE.tmp.PID.XXXXXX" for the destination path. */
static char *temp_name(const char *path) {
  const char *base = base_of(path);
  size_t dlen = (size_t)(base - path);
  size_t n = strlen(path) + 48;
  char *t = malloc(n);
  if (!t)
    return NULL;
  snprintf(t, n, "%.*s.%s.tmp.%ld.XXXXXX", (int)dlen, path, base, (long)getpid());
  return t;
}

static int is_open_temp(const char *name) {
  for (int i = 0; i < MAX_OPEN_TEMPS; i++) {
    const char *p = open_temps[i];
    if (p && strcmp(base_of(p), name) == 0)
      return 1;
  }
  return 0;
}

/* Removes the ".BASE.tmp.PID.XXXXXX" beside path whose writer is gone.
 * Best effort: any failure leaves the file where it is. */
static void remove_stale_temps(const char *path) {
  const char *base = base_of(path);
  size_t plen = strlen(base) + 6;
  char *prefix = malloc(plen + 1);
  char *dir = dir_of(path);
  DIR *d = prefix && dir ? opendir(dir) : NULL;
  if (d) {
    snprintf(prefix, plen + 1, ".%s.tmp.", base);
    long self = (long)getpid();
    struct dirent *e;
    while ((e = readdir(d))) {
      const char *name = e->d_name;
      if (strncmp(name, prefix, plen) != 0)
        continue;
      const char *p = name + plen, *q = p;
      long pid = 0;
      while (*q >= '0' && *q <= '9' && q - p < 10)
        pid = pid * 10 + (*q++ - '0');
      if (q == p || *q != '.' || strlen(q + 1) != 6 || pid <= 0)
        continue;
      if (pid == self ? is_open_temp(name) : (kill((pid_t)pid, 0) == 0 || errno != ESRCH))
        continue;
      struct stat st;
      if (fstatat(dirfd(d), name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode))
        unlinkat(dirfd(d), name, 0);
    }
    closedir(d);
  }
  free(prefix);
  free(dir);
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
  remove_stale_temps(path);
  int fd = -1;
#ifdef O_TMPFILE
  char *dir = force_named() ? NULL : dir_of(path);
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
    register_temp(f); /* before it exists: no moment leaves it unlisted */
    fd = mkostemp(f->temp, O_CLOEXEC);
    if (fd < 0) {
      int e = errno;
      unregister_temp(f);
      free(f->temp);
      f->temp = NULL;
      gf_atomic_abort(f);
      return gf_error_set(err, GF_ERR_IO, "%s: cannot create a temporary file: %s", path,
                          strerror(e));
    }
    mode_t um = umask(0);
    umask(um);
    fchmod(fd, 0666 & ~um);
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
  test_step("open");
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

/* Names the unnamed inode: the destination itself when it is absent
 * (*direct = 1), else a hidden temporary (f->temp, registered for the signal
 * handler before it exists, so that no moment leaves it unlisted). */
static gf_status name_unnamed(gf_atomic_file *f, int *direct, gf_error *err) {
  char proc[64];
  snprintf(proc, sizeof proc, "/proc/self/fd/%d", fileno(f->fp));
  *direct = 0;
  if (linkat(AT_FDCWD, proc, AT_FDCWD, f->dest, AT_SYMLINK_FOLLOW) == 0) {
    *direct = 1;
    return GF_OK;
  }
  int e = errno;
  for (int attempt = 0; e == EEXIST && attempt < 100; attempt++) {
    free(f->temp);
    f->temp = temp_name(f->dest);
    if (!f->temp) {
      e = ENOMEM;
      break;
    }
    size_t len = strlen(f->temp);
    static const char hex[] = "0123456789abcdef";
    uintptr_t seed = (uintptr_t)f ^ ((uintptr_t)getpid() << 16) ^ (uintptr_t)attempt * 2654435761u;
    for (int k = 0; k < 6; k++)
      f->temp[len - 6 + k] = hex[(seed >> (4 * k)) & 15];
    register_temp(f);
    if (linkat(AT_FDCWD, proc, AT_FDCWD, f->temp, AT_SYMLINK_FOLLOW) == 0)
      return GF_OK;
    e = errno;
    unregister_temp(f);
  }
  free(f->temp);
  f->temp = NULL;
  return gf_error_set(err, GF_ERR_IO, "%s: cannot name the temporary file: %s", f->dest,
                      strerror(e ? e : EIO));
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
  test_step("write");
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
  test_step("sync");
  int direct = 0;
  if (f->unnamed && name_unnamed(f, &direct, err) != GF_OK) {
    gf_atomic_abort(f);
    return GF_ERR_IO;
  }
  test_step("link");
  /* rename at once after the link: the only moment a kill -9 leaves a name
   * behind is between these two calls. */
  if (!direct && rename(f->temp, dest) != 0) {
    e = errno;
    gf_error_set(err, GF_ERR_IO, "%s: cannot rename the temporary file into place: %s", dest,
                 strerror(e));
    gf_atomic_abort(f);
    return GF_ERR_IO;
  }
  unregister_temp(f);
  test_step("rename");
  /* The data was flushed and synced above, so a close error here (a remote
   * file system) is reported, with the destination already in place. */
  int closed = fclose(f->fp);
  e = errno;
  f->fp = NULL;
  if (closed != 0)
    gf_error_set(err, GF_ERR_IO, "%s: write failed: %s", dest, strerror(e));
  free_file(f);
  return closed != 0 ? GF_ERR_IO : GF_OK;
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
