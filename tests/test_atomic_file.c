/* Atomic output: the destination changes only on commit, and no temporary
 * file is left in the folder either way; what a killed writer can leave
 * (gf/io.h) carries its PID and is removed by the next open of the same
 * destination. Kills come from the test hook GF_TEST_ATOMIC_KILL in a forked
 * child, so they land at an exact step. */
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "gf/io.h"
#include "test_support.h"

static int count_entries(const char *dir) {
  DIR *d = opendir(dir);
  int n = 0;
  struct dirent *e;
  if (!d) return -1;
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
  closedir(d);
  return n;
}

static char *slurp(const char *path) {
  void *data = NULL;
  size_t size = 0;
  if (gf_read_file(path, 0, &data, &size, NULL) != GF_OK) return NULL;
  return data;
}

/* The one entry of dir other than keep ("" when none, "?" when several). */
static const char *other_entry(const char *dir, const char *keep) {
  static char name[256];
  DIR *d = opendir(dir);
  struct dirent *e;
  int n = 0;
  name[0] = 0;
  if (!d) return "?";
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") && strcmp(e->d_name, keep)) {
      snprintf(name, sizeof name, "%s", n++ ? "?" : e->d_name);
    }
  closedir(d);
  return name;
}

static void touch(const char *dir, const char *name) {
  FILE *fp = fopen(gf_test_path(dir, name), "w");
  if (fp) fclose(fp);
}

static void on_term(int sig) {
  gf_atomic_abort_all_signal_safe();
  signal(sig, SIG_DFL);
  raise(sig);
}

/* Forks a writer of text into path, killed by the hook at step (with the
 * named fallback when named); returns its wait status and sets *pid. */
static int child_write(const char *path, const char *text, const char *step, int named,
                       pid_t *pid) {
  fflush(NULL);
  pid_t c = fork();
  if (c == 0) {
    signal(SIGTERM, on_term);
    setenv("GF_TEST_ATOMIC_KILL", step, 1);
    if (named) setenv("GF_TEST_ATOMIC_NO_TMPFILE", "1", 1);
    gf_atomic_file *f = NULL;
    FILE *fp = NULL;
    if (gf_atomic_open(path, &f, &fp, NULL) != GF_OK) _exit(3);
    for (int i = 0; i < 2000; i++) fputs(text, fp); /* 2000 copies: past the stdio buffer */
    _exit(gf_atomic_commit(f, NULL) == GF_OK ? 0 : 4);
  }
  int status = -1;
  waitpid(c, &status, 0);
  *pid = c;
  return status;
}

/* 1 if path holds exactly `copies` copies of text. */
static int holds(const char *path, const char *text, int copies) {
  void *data = NULL;
  size_t size = 0, n = strlen(text);
  if (gf_read_file(path, 0, &data, &size, NULL) != GF_OK) return 0;
  int ok = size == n * (size_t)copies;
  for (size_t i = 0; ok && i < size; i += n) ok = memcmp((char *)data + i, text, n) == 0;
  gf_free(data);
  return ok;
}

static int killed_by(int status, int sig) {
  return WIFSIGNALED(status) && WTERMSIG(status) == sig;
}

static void kill_tests(const char *dir) {
  char path[256], want[300];
  snprintf(path, sizeof path, "%s/k.txt", dir);
  gf_error err = {0};
  gf_atomic_file *f = NULL;
  FILE *fp = NULL;
  pid_t pid;

  /* Destination absent, killed right after the link: the O_TMPFILE inode was
   * linked straight to the destination, whole, and no other name exists. */
  CHECK(killed_by(child_write(path, "new ", "link", 0, &pid), SIGKILL));
  CHECK(holds(path, "new ", 2000));
  CHECK(strcmp(other_entry(dir, "k.txt"), "") == 0);
  /* Destination present, killed at each step before the link: nothing left. */
  const char *steps[] = {"open", "write", "sync"};
  for (int i = 0; i < 3; i++) {
    CHECK(killed_by(child_write(path, "newer ", steps[i], 0, &pid), SIGKILL));
    CHECK(holds(path, "new ", 2000));
    CHECK(strcmp(other_entry(dir, "k.txt"), "") == 0);
  }
  /* ... after the link: the one possible leftover, named with the child's
   * PID; the next open of the destination removes it (the child is gone). */
  CHECK(killed_by(child_write(path, "newer ", "link", 0, &pid), SIGKILL));
  CHECK(holds(path, "new ", 2000));
  snprintf(want, sizeof want, ".k.txt.tmp.%ld.", (long)pid);
  CHECK(strncmp(other_entry(dir, "k.txt"), want, strlen(want)) == 0);
  CHECK(strlen(other_entry(dir, "k.txt")) == strlen(want) + 6);
  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  CHECK(strcmp(other_entry(dir, "k.txt"), "") == 0);
  gf_atomic_abort(f);
  /* ... after the rename: the new file, whole. */
  CHECK(killed_by(child_write(path, "newer ", "rename", 0, &pid), SIGKILL));
  CHECK(holds(path, "newer ", 2000));
  CHECK(strcmp(other_entry(dir, "k.txt"), "") == 0);

  /* The named fallback: kill -9 mid-write leaves the child's temporary,
   * which the next open removes; SIGTERM (handled) leaves nothing. */
  CHECK(killed_by(child_write(path, "x", "write", 1, &pid), SIGKILL));
  CHECK(holds(path, "newer ", 2000));
  snprintf(want, sizeof want, ".k.txt.tmp.%ld.", (long)pid);
  CHECK(strncmp(other_entry(dir, "k.txt"), want, strlen(want)) == 0);
  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  CHECK(strcmp(other_entry(dir, "k.txt"), "") == 0);
  gf_atomic_abort(f);
  const char *term_steps[] = {"open:TERM", "write:TERM", "sync:TERM", "link:TERM"};
  for (int named = 0; named < 2; named++)
    for (int i = 0; i < 4; i++) {
      CHECK(killed_by(child_write(path, "x", term_steps[i], named, &pid), SIGTERM));
      CHECK(holds(path, "newer ", 2000));
      CHECK(strcmp(other_entry(dir, "k.txt"), "") == 0);
    }
  unlink(path);
  CHECK(killed_by(child_write(path, "y", "rename:TERM", 1, &pid), SIGTERM));
  CHECK(holds(path, "y", 2000));
  CHECK(strcmp(other_entry(dir, "k.txt"), "") == 0);

  /* Which leftovers an open removes: a dead PID's and this process's own
   * when not open, but not a live PID's, another destination's, or one
   * without a PID (older builds). pid, reaped above, is dead. */
  char name[5][128];
  snprintf(name[0], sizeof name[0], ".k.txt.tmp.%ld.abcdef", (long)pid);
  snprintf(name[1], sizeof name[1], ".k.txt.tmp.%ld.abcdef", (long)getpid());
  snprintf(name[2], sizeof name[2], ".k.txt.tmp.%ld.abcdef", (long)getppid());
  snprintf(name[3], sizeof name[3], ".j.txt.tmp.%ld.abcdef", (long)pid);
  snprintf(name[4], sizeof name[4], ".k.txt.tmp.abcdef");
  for (int i = 0; i < 5; i++) touch(dir, name[i]);
  CHECK_INT(count_entries(dir), 6);
  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  CHECK(!gf_test_exists(gf_test_path(dir, name[0])));
  CHECK(!gf_test_exists(gf_test_path(dir, name[1])));
  for (int i = 2; i < 5; i++) CHECK(gf_test_exists(gf_test_path(dir, name[i])));
  gf_atomic_abort(f);
  for (int i = 2; i < 5; i++) unlink(gf_test_path(dir, name[i]));
  unlink(path);
}

/* The named fallback in this process: the temporary carries the PID, a
 * second open of the same destination keeps the first one's (still open),
 * and the signal-safe abort removes both. */
static void named_tests(const char *dir) {
  char path[256], want[64];
  snprintf(path, sizeof path, "%s/n.txt", dir);
  snprintf(want, sizeof want, ".n.txt.tmp.%ld.", (long)getpid());
  gf_error err = {0};
  gf_atomic_file *f = NULL, *g = NULL;
  FILE *fp = NULL, *gp = NULL;
  setenv("GF_TEST_ATOMIC_NO_TMPFILE", "1", 1);
  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  fputs("named", fp);
  CHECK(strncmp(other_entry(dir, ""), want, strlen(want)) == 0);
  CHECK_OK(gf_atomic_commit(f, &err), &err);
  CHECK(holds(path, "named", 1));
  CHECK_INT(count_entries(dir), 1);
  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  CHECK_OK(gf_atomic_open(path, &g, &gp, &err), &err);
  CHECK_INT(count_entries(dir), 3);
  gf_atomic_abort_all_signal_safe();
  CHECK_INT(count_entries(dir), 1);
  gf_atomic_abort(f);
  gf_atomic_abort(g);
  CHECK(holds(path, "named", 1));
  unsetenv("GF_TEST_ATOMIC_NO_TMPFILE");
  unlink(path);
}

int main(void) {
  char dir[] = "/tmp/gf-atomic-XXXXXX";
  CHECK(mkdtemp(dir) != NULL);
  char path[256];
  snprintf(path, sizeof path, "%s/out.txt", dir);
  gf_error err = {0};
  gf_atomic_file *f = NULL;
  FILE *fp = NULL;

  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  fputs("first", fp);
  CHECK_INT(count_entries(dir), 0); /* O_TMPFILE: nothing visible while writing */
  CHECK_OK(gf_atomic_commit(f, &err), &err);
  char *s = slurp(path);
  CHECK(s && strcmp(s, "first") == 0);
  gf_free(s);
  CHECK_INT(count_entries(dir), 1);

  /* An aborted rewrite leaves the old content. */
  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  fputs("second, unfinished", fp);
  gf_atomic_abort(f);
  s = slurp(path);
  CHECK(s && strcmp(s, "first") == 0);
  gf_free(s);
  CHECK_INT(count_entries(dir), 1);

  /* A committed rewrite replaces it. */
  CHECK_OK(gf_atomic_open(path, &f, &fp, &err), &err);
  fputs("third", fp);
  CHECK_OK(gf_atomic_commit(f, &err), &err);
  s = slurp(path);
  CHECK(s && strcmp(s, "third") == 0);
  gf_free(s);
  CHECK_INT(count_entries(dir), 1);

  /* Errors: missing folder, a folder as the destination. */
  char bad[300];
  snprintf(bad, sizeof bad, "%s/no/such/dir/x", dir);
  CHECK_STATUS(gf_atomic_open(bad, &f, &fp, &err), GF_ERR_IO);
  CHECK(strstr(err.message, bad) != NULL);
  CHECK_STATUS(gf_atomic_open(dir, &f, &fp, &err), GF_ERR_IO);
  gf_atomic_abort(NULL);

  /* gf_read_file: limits and a missing file. */
  void *data = NULL;
  size_t size = 0;
  CHECK_STATUS(gf_read_file(path, 3, &data, &size, &err), GF_ERR_LIMIT);
  CHECK(data == NULL);
  CHECK_OK(gf_read_file(path, 5, &data, &size, &err), &err);
  CHECK_INT(size, 5);
  CHECK(((char *)data)[5] == 0);
  gf_free(data);
  snprintf(bad, sizeof bad, "%s/missing", dir);
  CHECK_STATUS(gf_read_file(bad, 0, &data, &size, &err), GF_ERR_IO);
  CHECK(strstr(err.message, "No such file") != NULL);

  unlink(path);
  kill_tests(dir);
  named_tests(dir);
  CHECK_INT(count_entries(dir), 0);
  rmdir(dir);
  return gf_test_finish("test_atomic_file");
}
