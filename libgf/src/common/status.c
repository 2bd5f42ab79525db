/* Result codes and the message buffer (gf/status.h). */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "gf/status.h"

const char *gf_status_string(gf_status status) {
  switch (status) {
  case GF_OK: return "success";
  case GF_ERR_ARGUMENT: return "invalid argument";
  case GF_ERR_IO: return "input/output error";
  case GF_ERR_FORMAT: return "corrupt or truncated data";
  case GF_ERR_UNSUPPORTED: return "unsupported version or feature";
  case GF_ERR_INVALID: return "invalid data";
  case GF_ERR_LIMIT: return "size limit exceeded";
  case GF_ERR_NOMEM: return "out of memory";
  case GF_ERR_NUMERIC: return "numerical failure";
  case GF_ERR_INTERNAL: return "internal error";
  }
  return "unknown status";
}

gf_status gf_error_set(gf_error *err, gf_status status, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    err->status = status;
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
    /* A message is one line: a newline from an embedded library message
     * would break the "gf-x: FILE: what" convention. */
    for (char *p = err->message; *p; p++)
      if (*p == '\n' || *p == '\r')
        *p = ' ';
  }
  return status;
}

void gf_error_prefix(gf_error *err, const char *prefix) {
  if (!err || !prefix)
    return;
  char tmp[GF_ERROR_MESSAGE_SIZE];
  size_t n = strlen(prefix);
  if (n > sizeof tmp - 3)
    n = sizeof tmp - 3;
  memcpy(tmp, prefix, n);
  tmp[n] = ':';
  tmp[n + 1] = ' ';
  size_t rest = strnlen(err->message, sizeof err->message);
  if (rest > sizeof tmp - n - 3)
    rest = sizeof tmp - n - 3;
  memcpy(tmp + n + 2, err->message, rest);
  tmp[n + 2 + rest] = 0;
  memcpy(err->message, tmp, sizeof tmp);
}

const char *gf_version(void) {
  return GF_VERSION_STRING;
}
