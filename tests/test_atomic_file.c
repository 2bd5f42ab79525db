/* Atomic output: the destination changes only on commit, and no temporary
 * file is left in the folder either way. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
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
  rmdir(dir);
  return gf_test_finish("test_atomic_file");
}
