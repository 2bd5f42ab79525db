/* gf-inspect: identify gf files by their content and summarize, validate
 * and picture them. Each kind of file has its own inspect_KIND.c. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "inspect.h"
#include "tool.h"

enum { OPT_FORMAT = 100, OPT_PNG, OPT_CHANNEL, OPT_ROWS, OPT_TRACE, OPT_LOOKUP, OPT_MESH };

static const tool_option options[] = {
    TOOL_OPT_HELP,
    TOOL_OPT_VERSION,
    TOOL_OPT_QUIET,
    TOOL_OPT_JSON("print one JSON object per file, one per line, on stdout"),
    {OPT_FORMAT, 'f', "format", "FMT",
     "mesh format of standard input: obj, ply, off, stl, drc or gltf (default: sniffed)"},
    {OPT_MESH, 0, "mesh", "NAME|INDEX",
     "glTF: read only this mesh (default: every mesh instance of the default scene)"},
    {OPT_PNG, 0, "png", "OUT",
     "write a picture of the file (a channel of an image, rows of a field)"},
    {OPT_CHANNEL, 0, "channel", "NAME", "the channel --png shows (default: P for geometry images)"},
    {OPT_ROWS, 0, "rows", "A:B", "the rows of a field --png shows (default: all)"},
    {OPT_TRACE, 0, "trace", NULL,
     "read rays 'ox oy oz dx dy dz' on stdin and trace them through a .gfp"},
    {OPT_LOOKUP, 0, "lookup", "MODE", "lookup mode for --trace: nearest, linear or refine"},
    {0, 0, NULL, NULL, NULL}};

static const tool_info info = {
    "gf-inspect", "[OPTIONS] FILE...",
    "Identify each FILE by its content (mesh, geometry image, geometry field, .gfp) and print a "
    "summary.",
    "Meshes: OBJ, PLY, OFF, STL, Draco .drc and glTF .gltf/.glb; '-' reads standard input.\n"
    "The summary counts vertices, faces, components, boundary loops, Euler characteristic,\n"
    "genus and every defect gf checks for. A file that cannot be read is reported on stderr\n"
    "and the exit status is 1; the other files are still inspected.",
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

static int inspect_one(const char *path, const inspect_options *o, gf_mesh_format format) {
  gf_error err = {0};
  int is_stdin = strcmp(path, "-") == 0;
  if (!is_stdin && format == GF_MESH_FORMAT_AUTO) {
    unsigned char head[8];
    size_t n = read_head(path, head, sizeof head);
    if (has_prefix(head, n, exr_magic, 4))
      return inspect_exr(path, NULL, 0, o);
    if (has_prefix(head, n, "GFPK", 4))
      return inspect_gfp(path, NULL, 0, o);
  }
  void *data = NULL;
  size_t size = 0;
  if (gf_read_file(path, 0, &data, &size, &err) != GF_OK)
    return tool_fail(&err);
  int rc;
  if (format == GF_MESH_FORMAT_AUTO && has_prefix(data, size, exr_magic, 4)) {
    tool_error("%s: OpenEXR files cannot be inspected from standard input", path);
    rc = TOOL_EXIT_FAILURE;
  } else if (format != GF_MESH_FORMAT_AUTO ||
             gf_mesh_format_sniff(data, size) != GF_MESH_FORMAT_AUTO) {
    rc = inspect_mesh(path, data, size, o);
  } else {
    tool_error("%s: not a file gf knows (a mesh, geometry image, geometry field or .gfp)",
               tool_input_name(path));
    rc = TOOL_EXIT_FAILURE;
  }
  gf_free(data);
  return rc;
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
    case OPT_CHANNEL: o.channel = value; break;
    case OPT_ROWS: o.rows = value; break;
    case OPT_TRACE: o.trace = 1; break;
    case OPT_LOOKUP: o.lookup = value; break;
    case OPT_MESH: o.mesh = value; break;
    default: break;
    }
  }
  o.json = args.json;
  o.mesh_format = (int)forced;
  if (args.operand_count == 0)
    tool_usage_error("no input file (use '-' for standard input)");
  if (o.png && args.operand_count > 1)
    tool_usage_error("--png takes exactly one input file");
  if (o.trace && args.operand_count > 1)
    tool_usage_error("--trace takes exactly one .gfp file");
  int stdin_uses = 0;
  for (int i = 0; i < args.operand_count; i++)
    stdin_uses += strcmp(args.operands[i], "-") == 0;
  if (stdin_uses > 1)
    tool_usage_error("standard input ('-') can be read only once");
  if (o.trace && stdin_uses)
    tool_usage_error("--trace reads rays on standard input; the .gfp must be a file");
  int rc = TOOL_EXIT_OK;
  for (int i = 0; i < args.operand_count; i++) {
    int r = inspect_one(args.operands[i], &o, forced);
    if (r != TOOL_EXIT_OK)
      rc = r;
  }
  free(args.operands);
  return rc;
}
