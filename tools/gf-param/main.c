/* gf-param: cut a manifold mesh into one disk and map it onto the unit
 * square, the first stage of a geometry image (Gu, Gortler and Hoppe 2002).
 * The work is gf_param_build() (gf/param.h); this file reads, writes and
 * reports. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "gf/param.h"
#include "report.h"
#include "tool.h"

enum {
  OPT_METHOD = 100,
  OPT_CORNERS,
  OPT_CORNER_VERTICES,
  OPT_LARGEST,
  OPT_SEAM_STEP,
  OPT_SEAM_GRID,
  OPT_ITERATIONS,
  OPT_AUGMENT,
  OPT_NO_FALLBACK,
  OPT_FORMAT,
  OPT_BINARY,
  OPT_MESH
};

static const tool_option options[] = {
    TOOL_OPT_HELP,
    TOOL_OPT_VERSION,
    TOOL_OPT_QUIET,
    TOOL_OPT_VERBOSE,
    TOOL_OPT_OUTPUT("write the parameterized mesh to FILE (.obj, .ply or .glb; - for standard output)"),
    TOOL_OPT_JSON("print counts, distortion and timings as one JSON object on stdout"),
    TOOL_OPT_THREADS,
    TOOL_OPT_PROGRESS,
    {OPT_METHOD, 'm', "method", "M",
     "stretch (default), conformal, mean-value, tutte, authalic, iterative-authalic or lscm"},
    {OPT_CORNERS, 0, "corners", "RULE", "corners of a disk: auto (default), length or salient"},
    {OPT_CORNER_VERTICES, 0, "corner-vertices", "A,B,C,D",
     "put the corners of a disk on these input vertices, counter-clockwise"},
    {OPT_LARGEST, 0, "largest", NULL, "keep the largest connected component instead of failing"},
    {OPT_SEAM_STEP, 0, "seam-step", "L",
     "the seam step: seam endpoints on multiples of 1/L (power of two, 4..1024; default 32)"},
    {OPT_SEAM_GRID, 0, "seam-grid", "L", "the same as --seam-step (its former name)"},
    {OPT_ITERATIONS, 0, "iterations", "N",
     "at most N iterations of an iterative method (default 12 for stretch)"},
    {OPT_AUGMENT, 0, "augment", "N",
     "at most N cut augmentations towards compressed parts (default 8; 0: none)"},
    {OPT_NO_FALLBACK, 0, "no-fallback", NULL,
     "fail instead of falling back when the method flips triangles"},
    {OPT_FORMAT, 'f', "format", "FMT",
     "output format: obj, ply or glb (default: from the name; obj for -)"},
    {OPT_BINARY, 0, "binary", NULL, "write PLY as binary little-endian"},
    {OPT_MESH, 0, "mesh", "NAME|INDEX",
     "glTF input: read only this mesh (default: every mesh instance of the default scene)"},
    {0, 0, NULL, NULL, NULL}};

static const tool_info info = {
    "gf-param", "[OPTIONS] IN -o OUT",
    "Cut a manifold triangle mesh into one disk and map it onto the unit square with low "
    "distortion and no flipped triangle.",
    "IN (OBJ, PLY, OFF, STL or Draco) must be one manifold, consistently oriented component\n"
    "(or give --largest). Disks are mapped directly; closed and multiply bounded surfaces of\n"
    "any genus are cut open first. OUT gets per-vertex uv in [0,1]^2; seam vertices are\n"
    "duplicated with bitwise equal positions, and the two sides of every cut land on the\n"
    "square's border mirrored exactly (formats/mesh-uv.md), so that a geometry image of size\n"
    "N with N-1 a multiple of the seam step is watertight. The default method minimizes\n"
    "stretch (area balancing); conformal and the other CGAL maps are available. A map that\n"
    "flips a triangle is replaced by a bijective one, and the report says so.",
    options};

static void parse_corners(const char *v, uint32_t c[4]) {
  const char *p = v;
  for (int k = 0; k < 4; k++) {
    char *end;
    unsigned long long x = strtoull(p, &end, 10);
    if (end == p || x > 0xfffffffeull || (k < 3 ? *end != ',' : *end != '\0') || *p == '-')
      tool_usage_error("--corner-vertices: '%s' is not four vertex indices A,B,C,D", v);
    c[k] = (uint32_t)x;
    p = end + 1;
  }
}

static void json_report(const char *in, const char *out, const gf_param_report *r, double t_read,
                        double t_write, int threads) {
  const gf_param_quality *q = &r->quality;
  const report_field fields[] = {
      REPORT_U("input_vertices", r->input_vertices),
      REPORT_U("input_faces", r->input_faces),
      REPORT_U("components", r->input_components),
      REPORT_U("vertices", r->vertices),
      REPORT_U("faces", r->faces),
      REPORT_I("euler", r->euler),
      REPORT_I("genus", r->genus),
      REPORT_U("boundary_loops", r->boundary_loops),
      REPORT_U("cut_edges", r->cut_edges),
      REPORT_D("cut_length", r->cut_length),
      REPORT_D("cut_length_relative", r->cut_length_relative),
      REPORT_I("augmentations", r->augmentations),
      REPORT_U("seam_pairs", r->seam_pairs),
      REPORT_U("seam_step", r->seam_step),
      REPORT_U("seam_grid", r->seam_step), /* its former name, kept for scripts */
      REPORT_U("split_edges", r->split_edges),
      REPORT_U("output_vertices", r->output_vertices),
      REPORT_U("output_faces", r->output_faces),
      REPORT_S("method", gf_param_method_name(r->method_used)),
      REPORT_S("method_requested", gf_param_method_name(r->method)),
      REPORT_B("fallback", r->fallback),
      REPORT_U("method_flips", r->method_flips),
      REPORT_I("iterations", r->iterations),
      REPORT_U("flipped_triangles", q->flipped_triangles),
      REPORT_U("degenerate_triangles", q->degenerate_triangles),
      REPORT_D("qc_mean", q->qc_mean),
      REPORT_D("qc_max", q->qc_max),
      REPORT_D("area_mean", q->area_mean),
      REPORT_D("area_max", q->area_max),
      REPORT_D("stretch_l2", q->stretch_l2),
      REPORT_D("stretch_max", q->stretch_max),
      REPORT_D("seconds", r->seconds),
      REPORT_OBJ("seconds_steps"),
      REPORT_D("prepare", r->seconds_prepare),
      REPORT_D("cut", r->seconds_cut),
      REPORT_D("layout", r->seconds_layout),
      REPORT_D("solve", r->seconds_solve),
      REPORT_D("check", r->seconds_check),
      REPORT_OBJ_END,
      REPORT_D("read_seconds", t_read),
      REPORT_D("write_seconds", t_write),
      REPORT_I("threads", threads),
  };
  tool_json j;
  report_begin(&j, in, out);
  report_fields(&j, fields, REPORT_COUNT(fields));
  report_end(&j);
}

int main(int argc, char **argv) {
  tool_args args;
  tool_init(&args, &info, argc, argv);
  gf_param_options po;
  memset(&po, 0, sizeof po);
  gf_mesh_write_options wo;
  memset(&wo, 0, sizeof wo);
  gf_mesh_read_options ro;
  memset(&ro, 0, sizeof ro);
  const char *value;
  int id;
  while ((id = tool_next_option(&args, &value))) {
    switch (id) {
    case OPT_METHOD: {
      int ok;
      po.method = gf_param_method_from_name(value, &ok);
      if (!ok || po.method == GF_PARAM_METHOD_DEFAULT)
        tool_usage_error("--method: unknown method '%s' (stretch, conformal, mean-value, tutte, "
                         "authalic, iterative-authalic or lscm)",
                         value);
      break;
    }
    case OPT_CORNERS:
      if (!strcmp(value, "auto"))
        po.corner_rule = GF_PARAM_CORNERS_AUTO;
      else if (!strcmp(value, "length"))
        po.corner_rule = GF_PARAM_CORNERS_LENGTH;
      else if (!strcmp(value, "salient"))
        po.corner_rule = GF_PARAM_CORNERS_SALIENT;
      else
        tool_usage_error("--corners: '%s' is not auto, length or salient", value);
      break;
    case OPT_CORNER_VERTICES:
      parse_corners(value, po.corner_vertices);
      po.fixed_corners = 1;
      break;
    case OPT_LARGEST: po.keep_largest = 1; break;
    case OPT_SEAM_STEP:
    case OPT_SEAM_GRID: {
      const char *name = id == OPT_SEAM_STEP ? "--seam-step" : "--seam-grid";
      long l = tool_parse_long(name, value, 4, 1024);
      if (l & (l - 1))
        tool_usage_error("%s: %ld is not a power of two", name, l);
      po.seam_step = (unsigned)l;
      break;
    }
    case OPT_ITERATIONS:
      po.iterations = (int)tool_parse_long("--iterations", value, 1, 1000);
      break;
    case OPT_AUGMENT: {
      long n = tool_parse_long("--augment", value, 0, 1000);
      po.augment = n ? (int)n : -1;
      break;
    }
    case OPT_NO_FALLBACK: po.no_fallback = 1; break;
    case OPT_MESH: ro.mesh = value; break;
    case OPT_FORMAT:
      if (!strcmp(value, "obj"))
        wo.format = GF_MESH_FORMAT_OBJ;
      else if (!strcmp(value, "ply"))
        wo.format = GF_MESH_FORMAT_PLY;
      else if (!strcmp(value, "glb"))
        wo.format = GF_MESH_FORMAT_GLTF;
      else
        tool_usage_error("--format: '%s' is not obj, ply or glb", value);
      break;
    case OPT_BINARY: wo.binary = 1; break;
    default: break;
    }
  }
  if (args.operand_count != 1)
    tool_usage_error("expected one input mesh, got %d", args.operand_count);
  /* With --format any name goes; glTF and binary PLY are binary data. */
  tool_check_output_ext(&args, "OUT.obj, OUT.ply or OUT.glb", wo.format ? NULL : "obj|ply|glb",
                        wo.format == GF_MESH_FORMAT_GLTF || wo.binary);
  int to_stdout = strcmp(args.output, "-") == 0;
  if (!wo.format) {
    gf_mesh_format f = to_stdout ? GF_MESH_FORMAT_OBJ : gf_mesh_format_from_path(args.output);
    if (f != GF_MESH_FORMAT_OBJ && f != GF_MESH_FORMAT_PLY && f != GF_MESH_FORMAT_GLTF)
      tool_usage_error("%s: the output must be .obj, .ply or .glb (or give --format)",
                       args.output);
    wo.format = f;
  }
  if (wo.binary && wo.format != GF_MESH_FORMAT_PLY)
    tool_usage_error("--binary applies to PLY only");
  const char *in = args.operands[0];
  const char *name = tool_input_name(in);

  gf_error err = {0};
  gf_mesh *mesh = NULL, *out = NULL;
  int rc = TOOL_EXIT_OK;
  double t_read = tool_seconds();
  if (gf_mesh_read(in, &ro, &mesh, &err)) {
    rc = tool_fail(&err);
    goto done;
  }
  t_read = tool_seconds() - t_read;
  po.threads = tool_threads(&args);
  tool_progress prog;
  tool_progress_begin(&prog, &args, "parameterizing");
  po.progress = tool_progress_callback;
  po.progress_user = &prog;
  gf_param_report rep;
  gf_status s = gf_param_build(mesh, &po, &out, NULL, &rep, &err);
  tool_progress_end(&prog);
  if (s) {
    gf_error_prefix(&err, name);
    if (s == GF_ERR_INVALID && rep.input_components > 1 && !po.keep_largest)
      tool_error("%s (--largest keeps the largest)", err.message);
    else
      rc = tool_fail(&err);
    if (!rc)
      rc = TOOL_EXIT_FAILURE;
    goto done;
  }
  char comment[160];
  snprintf(comment, sizeof comment, "gf-param %s: %s map onto the unit square", GF_VERSION_STRING,
           gf_param_method_name(rep.method_used));
  wo.comment = comment;
  double t_write = tool_seconds();
  if (gf_mesh_write(args.output, out, &wo, &err)) {
    rc = tool_fail(&err);
    goto done;
  }
  t_write = tool_seconds() - t_write;
  if (!args.quiet) {
    char fb[128] = "";
    if (rep.fallback)
      snprintf(fb, sizeof fb, " (fell back from %s: %zu flipped or flat)",
               gf_param_method_name(rep.method), rep.method_flips);
    tool_note(&args,
              "%s: %zu faces, genus %ld, %zu boundary loop%s -> disk of %zu vertices in %s; %s%s; "
              "qc %.3g (max %.3g), stretch %.3g, %zu flipped; %.3f s",
              name, rep.faces, rep.genus, rep.boundary_loops, rep.boundary_loops == 1 ? "" : "s",
              rep.output_vertices, to_stdout ? "standard output" : args.output,
              gf_param_method_name(rep.method_used), fb, rep.quality.qc_mean, rep.quality.qc_max,
              rep.quality.stretch_l2, rep.quality.flipped_triangles, rep.seconds);
    tool_verbose(&args, "read %.3f s, write %.3f s, %d threads", t_read, t_write, po.threads);
    if (args.verbose)
      tool_note(&args,
                "cut %zu edges (%.3g of the diagonal, %d augmentations), %zu seam pairs on a 1/%u "
                "grid, %zu split edges; seconds: prepare %.3f, cut %.3f, layout %.3f, solve %.3f, "
                "check %.3f",
                rep.cut_edges, rep.cut_length_relative, rep.augmentations, rep.seam_pairs,
                rep.seam_step, rep.split_edges, rep.seconds_prepare, rep.seconds_cut,
                rep.seconds_layout, rep.seconds_solve, rep.seconds_check);
  }
  if (args.json)
    json_report(in, args.output, &rep, t_read, t_write, po.threads);
done:
  gf_mesh_free(mesh);
  gf_mesh_free(out);
  free(args.operands);
  return rc;
}
