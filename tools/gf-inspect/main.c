/* gf-inspect: identify gf files by their content and summarize, validate
 * and picture them. Each kind of file has its own inspect_KIND.c. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "gf/trace.h"
#include "inspect.h"
#include "tool.h"

enum { OPT_FORMAT = 100, OPT_PNG, OPT_CHANNEL, OPT_ROWS, OPT_TRACE, OPT_LOOKUP, OPT_MESH };

static const tool_option options[] = {
    TOOL_OPT_HELP,
    TOOL_OPT_VERSION,
    TOOL_OPT_QUIET,
    TOOL_OPT_VERBOSE,
    TOOL_OPT_JSON("print one JSON object per file, one per line, on stdout"),
    TOOL_OPT_THREADS,
    {OPT_FORMAT, 'f', "format", "FMT",
     "mesh format of standard input: obj, ply, off, stl, drc or gltf (default: sniffed)"},
    {OPT_MESH, 0, "mesh", "NAME|INDEX",
     "glTF: read only this mesh (default: every mesh instance of the default scene)"},
    {OPT_PNG, 0, "png", "OUT.png",
     "write a picture of the file with a legend (- for standard output): a channel of a "
     "geometry image, rows of a field, a .gfp's field coverage, a mesh's uv layout"},
    {OPT_CHANNEL, 0, "channel", "NAME",
     "the channel --png shows of a geometry image: P (default), N, RGB, or one of P.X P.Y P.Z "
     "N.X N.Y N.Z R G B"},
    {OPT_ROWS, 0, "rows", "A:B", "the rows of a field --png shows (default: all)"},
    {OPT_TRACE, 0, "trace", NULL,
     "read rays 'ox oy oz dx dy dz' on stdin and trace them through a .gfp"},
    {OPT_LOOKUP, 0, "lookup", "MODE", "lookup mode for --trace: nearest, linear or refine"},
    {0, 0, NULL, NULL, NULL}};

static const tool_info info = {
    "gf-inspect", "[OPTIONS] FILE...",
    "Identify each FILE by its content (mesh, geometry image, geometry field, .gfp) and print a "
    "summary.",
    "Meshes: OBJ, PLY, OFF, STL, Draco .drc and glTF .gltf/.glb; '-' reads standard input,\n"
    "whatever its kind (told apart by its content, as for files). The summary counts\n"
    "vertices, faces, components, boundary loops, Euler characteristic, genus and every\n"
    "defect gf checks for. A file that cannot be read is reported on stderr (with --json,\n"
    "also as {\"file\": ..., \"error\": ...} on stdout) and the exit status is 1; the other\n"
    "files are still inspected. Options that do not apply to a file's kind are refused.",
    options};

static const unsigned char exr_magic[4] = {0x76, 0x2f, 0x31, 0x01};

static int has_prefix(const void *data, size_t size, const void *magic, size_t n) {
  return size >= n && memcmp(data, magic, n) == 0;
}

/* Reads only the first bytes: EXR and .gfp inspectors open the file
 * themselves, so a large field is never loaded just to be identified. */
static size_t read_head(const char *path, unsigned char *buf, size_t cap) {
  FILE *fp = fopen(path, "rb");
  if (!fp)
    return 0;
  size_t n = fread(buf, 1, cap, fp);
  fclose(fp);
  return n;
}

/* The kinds' options: one that does nothing for this kind is bad usage. */
void inspect_check_kind(const char *name, const char *kind, const inspect_options *o) {
  int gimage = !strcmp(kind, "geometry image"), field = !strcmp(kind, "geometry field");
  int gfp = !strcmp(kind, ".gfp file");
  if (o->trace && !gfp)
    tool_usage_error("%s: --trace traces rays through a .gfp file, not a %s", name, kind);
  if (o->channel && !gimage)
    tool_usage_error("%s: --channel picks a geometry image's channel; this is a %s", name, kind);
  if (o->rows && !field)
    tool_usage_error("%s: --rows picks a geometry field's rows; this is a %s", name, kind);
}

static int inspect_one(const char *path, const inspect_options *o, gf_mesh_format format) {
  gf_error err = {0};
  int is_stdin = strcmp(path, "-") == 0;
  const char *name = tool_input_name(path);
  if (!is_stdin && format == GF_MESH_FORMAT_AUTO) {
    unsigned char head[8];
    size_t n = read_head(path, head, sizeof head);
    if (has_prefix(head, n, exr_magic, 4))
      return inspect_exr(path, NULL, 0, o);
    if (has_prefix(head, n, "GFPK", 4)) {
      inspect_check_kind(name, ".gfp file", o);
      return inspect_gfp(path, NULL, 0, o);
    }
  }
  void *data = NULL;
  size_t size = 0;
  if (gf_read_file(path, 0, &data, &size, &err) != GF_OK)
    return tool_fail(&err);
  int rc;
  if (format == GF_MESH_FORMAT_AUTO && has_prefix(data, size, exr_magic, 4)) {
    rc = inspect_exr(path, data, size, o); /* standard input: sniffed like a file */
  } else if (format == GF_MESH_FORMAT_AUTO && has_prefix(data, size, "GFPK", 4)) {
    inspect_check_kind(name, ".gfp file", o);
    rc = inspect_gfp(path, data, size, o);
  } else if (format != GF_MESH_FORMAT_AUTO ||
             gf_mesh_format_sniff(data, size) != GF_MESH_FORMAT_AUTO) {
    inspect_check_kind(name, "mesh", o);
    rc = inspect_mesh(path, data, size, o);
  } else {
    tool_error("%s: not a file gf knows (a mesh, geometry image, geometry field or .gfp)", name);
    rc = TOOL_EXIT_FAILURE;
  }
  gf_free(data);
  return rc;
}

/* --json: a file that failed before its report still gets an object. */
static void json_failure(const char *path) {
  tool_json j;
  json_begin(&j, stdout, 0);
  json_object_begin(&j);
  json_key(&j, "file"), json_string(&j, path);
  json_key(&j, "error"), json_string(&j, tool_last_error());
  json_object_end(&j);
  json_end(&j);
}

/* "A:B" with A < B, whole numbers: exit 2 otherwise. */
static void check_rows(const char *v) {
  char *end = NULL;
  unsigned long a = strtoul(v, &end, 10);
  if (end == v || *end != ':' || *v == '-')
    tool_usage_error("--rows: '%s' is not A:B (rows A to B-1)", v);
  const char *second = end + 1;
  unsigned long b = strtoul(second, &end, 10);
  if (end == second || *end || *second == '-')
    tool_usage_error("--rows: '%s' is not A:B (rows A to B-1)", v);
  if (a >= b)
    tool_usage_error("--rows: %s is empty (A must be below B)", v);
}

static void check_channel(const char *v) {
  static const char *names[] = {"P",   "N",   "RGB", "color", "P.X", "P.Y", "P.Z",
                                "N.X", "N.Y", "N.Z", "R",     "G",   "B"};
  for (size_t i = 0; i < sizeof names / sizeof *names; i++)
    if (strcmp(v, names[i]) == 0)
      return;
  tool_usage_error("--channel: '%s' is not a channel of a geometry image (P, N, RGB, or one of "
                   "P.X P.Y P.Z N.X N.Y N.Z R G B)",
                   v);
}

int main(int argc, char **argv) {
  tool_args args;
  tool_init(&args, &info, argc, argv);
  inspect_options o = {0};
  o.args = &args;
  const char *value;
  int id;
  gf_mesh_format forced = GF_MESH_FORMAT_AUTO;
  while ((id = tool_next_option(&args, &value))) {
    switch (id) {
    case OPT_FORMAT: {
      int ok = 0;
      forced = gf_mesh_format_from_name(value, &ok);
      if (!ok || forced == GF_MESH_FORMAT_AUTO)
        tool_usage_error("--format: unknown mesh format '%s'", value);
      break;
    }
    case OPT_PNG: o.png = value; break;
    case OPT_CHANNEL:
      check_channel(value);
      o.channel = value;
      break;
    case OPT_ROWS:
      check_rows(value);
      o.rows = value;
      break;
    case OPT_TRACE: o.trace = 1; break;
    case OPT_LOOKUP: {
      gf_lookup mode;
      if (!gf_lookup_from_name(value, &mode))
        tool_usage_error("--lookup: unknown mode '%s' (nearest, linear or refine)", value);
      o.lookup = value;
      break;
    }
    case OPT_MESH: o.mesh = value; break;
    default: break;
    }
  }
  o.json = args.json;
  o.mesh_format = (int)forced;
  if (args.operand_count == 0)
    tool_usage_error("no input file (use '-' for standard input)");
  if ((o.channel || o.rows) && !o.png)
    tool_usage_error("--channel and --rows choose what --png shows: give --png");
  if (o.lookup && !o.trace)
    tool_usage_error("--lookup applies to --trace only");
  if (o.png && args.operand_count > 1)
    tool_usage_error("--png takes exactly one input file");
  if (o.trace && args.operand_count > 1)
    tool_usage_error("--trace takes exactly one .gfp file");
  if (o.trace && o.png)
    tool_usage_error("--trace and --png exclude each other");
  if (o.trace && !args.json)
    tool_claim_stdout("--trace");
  if (o.png)
    tool_check_output_path("--png", o.png, "png", 1);
  if (o.trace)
    tool_claim_stdin("--trace (its rays)");
  for (int i = 0; i < args.operand_count; i++)
    if (strcmp(args.operands[i], "-") == 0)
      tool_claim_stdin("the input '-'");
  int rc = TOOL_EXIT_OK;
  for (int i = 0; i < args.operand_count; i++) {
    unsigned long before = tool_json_documents;
    double t0 = tool_seconds();
    int r = inspect_one(args.operands[i], &o, forced);
    tool_verbose(&args, "%s: inspected in %.3f s", tool_input_name(args.operands[i]),
                 tool_seconds() - t0);
    if (r != TOOL_EXIT_OK && args.json && tool_json_documents == before && !o.trace)
      json_failure(args.operands[i]);
    if (r != TOOL_EXIT_OK)
      rc = r;
  }
  free(args.operands);
  return rc;
}
