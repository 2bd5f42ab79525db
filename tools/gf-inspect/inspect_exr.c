/* gf-inspect on OpenEXR files: tells a geometry image (channels P.X P.Y P.Z,
 * formats/gimage.md) from a geometry field (channels U V and the int
 * attribute gfFieldN, formats/field.md) and hands the file to the
 * inspector of its kind. */
#include <string.h>

#include "gf/gimage.h"
#include "gf/io.h"
#include "inspect.h"
#include "tool.h"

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
  const char *name = tool_input_name(path);
  if (gf_exr_read_info(data, size, name, &info, &err)) {
    rc = tool_fail(&err);
  } else if (info.is_gimage) {
    inspect_check_kind(name, "geometry image", o);
    rc = inspect_gimage_exr(path, data, size, o);
  } else if (info.field_n >= 0 || (info.channel_count == 2 && strcmp(info.channels[0], "U") == 0 &&
                                   strcmp(info.channels[1], "V") == 0)) {
    inspect_check_kind(name, "geometry field", o);
    /* gf_field_read() reads a regular file itself, by rows: standard input
     * goes through an unlinked copy. */
    const char *file = owned ? path : tool_bytes_file(data, size);
    gf_free(owned);
    owned = NULL;
    rc = file ? inspect_field_exr(file, path, o) : TOOL_EXIT_FAILURE;
  } else {
    char list[256] = "";
    size_t used = 0;
    for (int i = 0; i < info.channel_count && i < GF_EXR_MAX_CHANNELS && used + 34 < sizeof list;
         i++)
      used +=
          (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? " " : "", info.channels[i]);
    tool_error("%s: an OpenEXR image that is neither a geometry image (P.X P.Y P.Z) nor a geometry "
               "field (U V, gfFieldN); its channels: %s",
               name, info.channel_count ? list : "none");
    rc = TOOL_EXIT_FAILURE;
  }
  gf_free(owned);
  return rc;
}
