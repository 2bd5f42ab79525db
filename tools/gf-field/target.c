/* gf-field --target-error (target.h). */
#include "target.h"

#include <stdlib.h>
#include <string.h>

#include "report.h"

void target_init(field_target *t) {
  memset(t, 0, sizeof *t);
  t->options.mode = GF_LOOKUP_REFINE;
  t->options.seed = 1;
}

static void parse_ladder(field_target *t, const char *v) {
  char buf[256];
  if (strlen(v) >= sizeof buf)
    tool_usage_error("--ladder: '%s' is too long", v);
  strcpy(buf, v);
  t->ladder_count = 0;
  for (char *p = strtok(buf, ","); p; p = strtok(NULL, ",")) {
    if (t->ladder_count == GF_TARGET_MAX_LADDER)
      tool_usage_error("--ladder: at most %d values", GF_TARGET_MAX_LADDER);
    long n = tool_parse_long("--ladder", p, GF_FIELD_MIN_N, GF_FIELD_MAX_N);
    if (t->ladder_count && n <= (long)t->ladder[t->ladder_count - 1])
      tool_usage_error("--ladder: '%s' must ascend", v);
    t->ladder[t->ladder_count++] = (uint32_t)n;
  }
  if (!t->ladder_count)
    tool_usage_error("--ladder: '%s' names no n", v);
}

int target_option(field_target *t, int id, const char *value) {
  switch (id) {
  case TARGET_OPT_ERROR: t->error = tool_parse_double("--target-error", value, 1e-6, 1); return 1;
  case TARGET_OPT_LOOKUP:
    if (!gf_lookup_from_name(value, &t->options.mode))
      tool_usage_error("--lookup: unknown lookup '%s' (nearest, linear or refine)", value);
    break;
  case TARGET_OPT_TOLERANCE:
    t->options.tolerance = tool_parse_double("--tolerance", value, 1e-9, 1);
    break;
  case TARGET_OPT_LADDER: parse_ladder(t, value); break;
  case TARGET_OPT_RAYS:
    t->options.rays = (uint32_t)tool_parse_long("--rays", value, 64, 1L << 26);
    break;
  case TARGET_OPT_SEED:
    t->options.seed = (uint64_t)tool_parse_long("--seed", value, 0, 0x7fffffffffffffffL);
    break;
  default: return 0;
  }
  t->other_given = 1;
  return 1;
}

void target_check(const field_target *t, int n_given, int rows_given, int merge, int dry_run,
                  int brute) {
  if (!(t->error > 0)) {
    if (t->other_given)
      tool_usage_error("--lookup, --tolerance, --ladder, --rays and --seed go with --target-error");
    return;
  }
  if (n_given)
    tool_usage_error("--n and --target-error exclude each other");
  if (rows_given || merge || dry_run)
    tool_usage_error("--target-error builds the whole field: no --rows, --tile, --merge or "
                     "--dry-run");
  (void)brute;
}

gf_status target_build(field_target *t, const tool_args *args, const gf_gimage *img,
                       const gf_field_options *fo, gf_field **field, gf_field_report *report,
                       gf_error *err) {
  t->options.threads = fo->threads;
  gf_status s =
      gf_field_build_for_target(img, t->error, t->ladder_count ? t->ladder : NULL, t->ladder_count,
                                fo, &t->options, field, &t->report, err);
  for (uint32_t i = 0; i < t->report.tried && args->verbose; i++)
    tool_note(args, "n = %u: %s error %.4g (%llu of %llu rays wrong) built in %.3f s, measured "
                 "in %.3f s",
                 t->report.n[i], gf_lookup_name(t->options.mode), t->report.measure[i].error,
                 (unsigned long long)(t->report.measure[i].false_hits +
                                      t->report.measure[i].false_misses +
                                      t->report.measure[i].far_hits),
                 (unsigned long long)t->report.measure[i].rays, t->report.build_seconds[i],
                 t->report.measure[i].seconds);
  if (s == GF_OK) {
    *report = t->report.field;
    const gf_target_measure *m = &t->report.measure[t->report.chosen];
    tool_note(args, "n = %u: %s error %.4g meets --target-error %g (%u n tried)",
              t->report.n[t->report.chosen], gf_lookup_name(t->options.mode), m->error, t->error,
              t->report.tried);
  }
  return s;
}

void target_json(tool_json *j, const field_target *t) {
  const double tol = t->options.tolerance > 0 ? t->options.tolerance : GF_TARGET_DEFAULT_TOLERANCE;
  const report_field head[] = {
      REPORT_OBJ("target"),
      REPORT_D("target_error", t->error),
      REPORT_S("lookup", gf_lookup_name(t->options.mode)),
      REPORT_S("metric", "wrong_fraction"),
      REPORT_D("tolerance", tol),
      REPORT_U("rays", t->options.rays ? t->options.rays : GF_TARGET_DEFAULT_RAYS),
      REPORT_U("seed", t->options.seed),
      REPORT_I("chosen_n", t->report.chosen >= 0 ? (int)t->report.n[t->report.chosen] : -1),
  };
  report_fields(j, head, REPORT_COUNT(head));
  json_key(j, "tried");
  json_array_begin(j);
  for (uint32_t i = 0; i < t->report.tried; i++) {
    const gf_target_measure *m = &t->report.measure[i];
    const report_field f[] = {
        REPORT_U("n", t->report.n[i]),
        REPORT_D("error", m->error),
        REPORT_U("exact_hits", m->exact_hits),
        REPORT_U("false_hits", m->false_hits),
        REPORT_U("false_misses", m->false_misses),
        REPORT_U("far_hits", m->far_hits),
        REPORT_D("max_distance", m->max_distance),
        REPORT_D("build_seconds", t->report.build_seconds[i]),
        REPORT_D("measure_seconds", m->seconds),
        REPORT_B("meets", m->error <= t->error),
    };
    json_object_begin(j);
    report_fields(j, f, REPORT_COUNT(f));
    json_object_end(j);
  }
  json_array_end(j);
  const report_field end[] = {REPORT_OBJ_END};
  report_fields(j, end, REPORT_COUNT(end));
}
