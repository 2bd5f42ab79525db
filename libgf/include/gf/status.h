/* gf/status.h - result codes and error messages shared by every libgf call.
 *
 * Every fallible libgf function returns a gf_status (GF_OK is 0) and, when a
 * gf_error is passed, fills its message with one human-readable line that names
 * the file (when there is one), what is wrong and where (line or byte offset).
 * libgf never prints and never exits; the caller decides what to show. Passing
 * NULL for the gf_error is allowed: the status alone is then returned.
 */
#ifndef GF_STATUS_H
#define GF_STATUS_H

#include <stddef.h>

#if defined(_WIN32) && defined(GF_BUILDING_LIBRARY)
#define GF_API __declspec(dllexport)
#elif defined(GF_BUILDING_LIBRARY) && (defined(__GNUC__) || defined(__clang__))
#define GF_API __attribute__((visibility("default")))
#else
#define GF_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define GF_VERSION_MAJOR 0
#define GF_VERSION_MINOR 1
#define GF_VERSION_PATCH 0
#define GF_VERSION_STRING "0.1.0"

typedef enum gf_status {
  GF_OK = 0,
  GF_ERR_ARGUMENT,    /* the caller passed an invalid argument or option */
  GF_ERR_IO,          /* a file could not be opened, read, written or renamed */
  GF_ERR_FORMAT,      /* the data is corrupt, truncated or not of the expected kind */
  GF_ERR_UNSUPPORTED, /* well-formed, but a version or feature libgf does not handle */
  GF_ERR_INVALID,     /* rejected by validation: NaN, non-manifold, wrong topology... */
  GF_ERR_LIMIT,       /* a size exceeds a documented or caller-given limit */
  GF_ERR_NOMEM,       /* an allocation failed */
  GF_ERR_NUMERIC,     /* a numerical method failed (solver did not converge...) */
  GF_ERR_INTERNAL     /* a bug in libgf: please report it */
} gf_status;

#define GF_ERROR_MESSAGE_SIZE 1024

/* Filled by a failing call. The message never ends in a newline. */
typedef struct gf_error {
  gf_status status;
  char message[GF_ERROR_MESSAGE_SIZE];
} gf_error;

/* A short constant description of a status ("corrupt or truncated data", ...). */
GF_API const char *gf_status_string(gf_status status);

/* Sets err (when non-NULL) to status and a printf-formatted message and returns
 * status, so that a caller can write `return gf_error_set(err, ...)`. */
GF_API gf_status gf_error_set(gf_error *err, gf_status status, const char *fmt, ...)
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Prepends "prefix: " to an existing message (used to add a file name). */
GF_API void gf_error_prefix(gf_error *err, const char *prefix);

/* Long-running calls report progress through this callback (fraction in
 * [0,1], from the calling thread only); NULL means no reporting. */
typedef void (*gf_progress_fn)(void *user, double fraction);

/* The library's version as "MAJOR.MINOR.PATCH". */
GF_API const char *gf_version(void);

#ifdef __cplusplus
}
#endif
#endif
