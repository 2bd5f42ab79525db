/* The --json report of the one-input, one-output commands (report.h). */
#include "report.h"

#include <stdio.h>

void report_begin(tool_json *j, const char *input, const char *output) {
  json_begin(j, stdout, 1);
  json_object_begin(j);
  json_key(j, "input");
  json_string(j, input);
  json_key(j, "output");
  json_string(j, output);
}

void report_fields(tool_json *j, const report_field *fields, size_t count) {
  for (size_t k = 0; k < count; k++) {
    const report_field *f = &fields[k];
    if (f->type == REPORT_OBJECT_END) {
      json_object_end(j);
      continue;
    }
    json_key(j, f->key);
    switch (f->type) {
    case REPORT_UINT: json_uint(j, f->v.u); break;
    case REPORT_INT: json_int(j, f->v.i); break;
    case REPORT_DOUBLE: json_double(j, f->v.d); break;
    case REPORT_BOOL: json_bool(j, (int)f->v.i); break;
    case REPORT_STRING: json_string(j, f->v.s); break;
    case REPORT_OBJECT: json_object_begin(j); break;
    case REPORT_OBJECT_END: break;
    }
  }
}

void report_end(tool_json *j) {
  json_object_end(j);
  json_end(j);
}
