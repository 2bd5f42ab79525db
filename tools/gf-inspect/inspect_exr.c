/* gf-inspect on OpenEXR files: tells a geometry image (channels P.X P.Y P.Z,
 * formats/gimage.md) from a geometry field (channels U V and the int
 * attribute gfFieldN, formats/field.md) and hands the file to the
 * inspector of its kind. */
#include <string.h>

#include "gf/gimage.h"
#include "gf/io.h"
#include "inspect.h"

/* The file inspect_exr() read, for inspect_gimage_exr() to reuse instead of
 * reading it again (the inspectors' signatures take only a path). */
const void *inspect_exr_data;
size_t inspect_exr_size;

int inspect_exr(const char *path, const void *data, size_t size, const inspect_options *o) {
  void *owned = NULL;
  gf_error err = {0};
  if (!data) {
    if (gf_read_file(path, 0, &owned, &size, &err))
      return tool_fail(&err);
    data = owned;
  }
  gf_exr_info info;
  int rc;
  if (gf_exr_read_info(data, size, path, &info, &err)) {
    rc = tool_fail(&err);
  } else if (info.is_gimage) {
    if (inspect_gimage_exr) {
      inspect_exr_data = data;
      inspect_exr_size = size;
      rc = inspect_gimage_exr(path, o);
      inspect_exr_data = NULL;
      inspect_exr_size = 0;
    } else {
      tool_error("%s: geometry images are not supported by this build", path);
      rc = TOOL_EXIT_FAILURE;
    }
  } else if (info.field_n >= 0 || (info.channel_count == 2 && strcmp(info.channels[0], "U") == 0 &&
                                   strcmp(info.channels[1], "V") == 0)) {
    if (inspect_field_exr) {
      gf_free(owned);
      owned = NULL;
      rc = inspect_field_exr(path, o);
    } else {
      tool_error("%s: geometry fields are not supported by this build", path);
      rc = TOOL_EXIT_FAILURE;
    }
  } else {
    char list[256] = "";
    size_t used = 0;
    for (int i = 0; i < info.channel_count && i < GF_EXR_MAX_CHANNELS && used + 34 < sizeof list;
         i++)
      used +=
          (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? " " : "", info.channels[i]);
    tool_error("%s: an OpenEXR image that is neither a geometry image (P.X P.Y P.Z) nor a geometry "
               "field (U V, gfFieldN); its channels: %s",
               path, info.channel_count ? list : "none");
    rc = TOOL_EXIT_FAILURE;
  }
  gf_free(owned);
  return rc;
}
