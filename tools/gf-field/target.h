/* gf-field --target-error: the smallest n of a ladder whose lookup error
 * meets a target (gf_field_build_for_target, gf/trace.h), its options and
 * its part of the --json report. */
#ifndef GF_FIELD_TARGET_H
#define GF_FIELD_TARGET_H

#include "gf/trace.h"
#include "tool.h"

/* The options, after OPT_FIRST_TARGET in gf-field's option ids. */
enum {
  TARGET_OPT_ERROR = 200,
  TARGET_OPT_LOOKUP,
  TARGET_OPT_TOLERANCE,
  TARGET_OPT_LADDER,
  TARGET_OPT_RAYS,
  TARGET_OPT_SEED
};

#define TARGET_OPTIONS                                                                           \
  {TARGET_OPT_ERROR, 0, "target-error", "E",                                                     \
   "pick the smallest n of the ladder whose lookup error (fraction of wrong test rays) is <= E"}, \
      {TARGET_OPT_LOOKUP, 0, "lookup", "L",                                                      \
       "the lookup --target-error measures: refine (default), linear or nearest"},               \
      {TARGET_OPT_TOLERANCE, 0, "tolerance", "F",                                                \
       "a hit farther than F of the diagonal from the exact one is wrong (default 0.01)"},       \
      {TARGET_OPT_LADDER, 0, "ladder", "N,N,...",                                                \
       "the n --target-error tries, ascending (default 4,6,8,12,16,24,32)"},                     \
      {TARGET_OPT_RAYS, 0, "rays", "R", "test rays --target-error traces (default 32768)"},      \
      {TARGET_OPT_SEED, 0, "seed", "S", "the test rays' seed (default 1)"}

typedef struct field_target {
  double error; /* --target-error, or 0 */
  gf_target_options options;
  uint32_t ladder[GF_TARGET_MAX_LADDER];
  size_t ladder_count; /* 0: the default */
  int other_given;     /* a target option other than --target-error */
  gf_target_report report;
} field_target;

void target_init(field_target *t);
/* Takes one of the options above; 0 for another id. Exits 2 on a bad value. */
int target_option(field_target *t, int id, const char *value);
/* After parsing: the options that go with it (exit 2 otherwise). */
void target_check(const field_target *t, int n_given, int rows_given, int merge, int dry_run,
                  int brute);
/* The search; on success *field is the chosen field and *report the build's. */
gf_status target_build(field_target *t, const tool_args *args, const gf_gimage *img,
                       const gf_field_options *fo, gf_field **field, gf_field_report *report,
                       gf_error *err);
/* --json: "target": {...} with every n tried. */
void target_json(tool_json *j, const field_target *t);

#endif
