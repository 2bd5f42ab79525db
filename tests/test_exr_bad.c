/* Replays the bad-input corpus of geometry images and fields, tests/bad/exr
 * (made by tests/make_bad_exr.c), as its README.md's table says: every file
 * is refused by the reader of its kind with the status listed and a message
 * that starts with the file's path and contains the fragment, and returns
 * no object. Every .exr in the folder must have a row. Under the sanitizer
 * build a crash, a leak or a huge allocation fails the test too.
 *
 * `test_exr_bad --print` prints what each file gives (to fill the table). */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/field.h"
#include "gf/gimage.h"
#include "test_support.h"

static const char *const status_names[] = {
    "OK",    "GF_ERR_ARGUMENT", "GF_ERR_IO",    "GF_ERR_FORMAT",  "GF_ERR_UNSUPPORTED",
    "GF_ERR_INVALID", "GF_ERR_LIMIT", "GF_ERR_NOMEM", "GF_ERR_NUMERIC", "GF_ERR_INTERNAL"};

static const char *status_name(gf_status s) {
  return (unsigned)s < sizeof status_names / sizeof *status_names ? status_names[s] : "?";
}

static gf_status read_kind(const char *kind, const char *path, gf_error *err, int *got_object) {
  *got_object = 0;
  if (strcmp(kind, "field") == 0) {
    gf_field *f = NULL;
    gf_status s = gf_field_read(path, NULL, &f, err);
    *got_object = f != NULL;
    gf_field_free(f);
    return s;
  }
  gf_gimage *g = NULL;
  gf_status s = gf_gimage_read(path, &g, err);
  *got_object = g != NULL;
  gf_gimage_free(g);
  return s;
}

/* Strips blanks and backquotes around a table cell, in place. */
static char *cell(char *s) {
  while (*s == ' ' || *s == '`')
    s++;
  size_t n = strlen(s);
  while (n && (s[n - 1] == ' ' || s[n - 1] == '`'))
    s[--n] = 0;
  return s;
}

int main(int argc, char **argv) {
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/exr", GF_TEST_BAD);
  if (argc > 1 && strcmp(argv[1], "--print") == 0) {
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
      size_t n = strlen(e->d_name);
      if (n < 5 || strcmp(e->d_name + n - 4, ".exr"))
        continue;
      const char *path = gf_test_path(dir, e->d_name);
      gf_error err = {0};
      int obj;
      gf_status s = read_kind(e->d_name[0] == 'f' ? "field" : "gimage", path, &err, &obj);
      printf("%s\t%s\t%s\n", e->d_name, status_name(s), err.message);
    }
    if (d)
      closedir(d);
    return 0;
  }
  FILE *readme = fopen(gf_test_path(dir, "README.md"), "r");
  CHECK(readme != NULL);
  if (!readme)
    return gf_test_finish("test_exr_bad");
  char line[1024];
  char listed[128][64];
  int rows = 0;
  /* | `file` | what | `kind` | `STATUS` | `fragment` | */
  while (fgets(line, sizeof line, readme)) {
    if (strncmp(line, "| `", 3) != 0)
      continue;
    char *f[6] = {0};
    int k = 0;
    for (char *p = strtok(line + 1, "|"); p && k < 6; p = strtok(NULL, "|"))
      f[k++] = p;
    if (k < 5) {
      gf_test_fail(__FILE__, __LINE__, "README row with %d cells", k);
      continue;
    }
    const char *file = cell(f[0]), *kind = cell(f[2]), *want = cell(f[3]), *frag = cell(f[4]);
    if (rows < 128)
      snprintf(listed[rows], sizeof listed[rows], "%s", file);
    rows++;
    const char *path = gf_test_path(dir, file);
    gf_error err = {0};
    int obj = 0;
    gf_status s = read_kind(kind, path, &err, &obj);
    gf_test_checks++;
    if (strcmp(status_name(s), want) != 0)
      gf_test_fail(__FILE__, __LINE__, "%s: %s (%s), expected %s", file, status_name(s),
                   err.message, want);
    CHECK(!obj);
    gf_test_checks++;
    size_t pl = strlen(path);
    if (strncmp(err.message, path, pl) != 0 || strncmp(err.message + pl, ": ", 2) != 0 ||
        !strstr(err.message, frag))
      gf_test_fail(__FILE__, __LINE__, "%s: message \"%s\" does not name the file or lacks \"%s\"",
                   file, err.message, frag);
  }
  fclose(readme);
  CHECK(rows >= 40);
  /* Every file of the folder is in the table. */
  DIR *d = opendir(dir);
  struct dirent *e;
  while (d && (e = readdir(d))) {
    size_t n = strlen(e->d_name);
    if (n < 5 || strcmp(e->d_name + n - 4, ".exr"))
      continue;
    int found = 0;
    for (int r = 0; r < rows && r < 128; r++)
      found |= strcmp(listed[r], e->d_name) == 0;
    if (!found)
      gf_test_fail(__FILE__, __LINE__, "%s is not in README.md", e->d_name);
    gf_test_checks++;
  }
  if (d)
    closedir(d);
  return gf_test_finish("test_exr_bad");
}
