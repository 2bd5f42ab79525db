/* The C side of the C++ mesh readers: mesh_io.c sniffs the format, bounds
 * the input, and hands the whole file (NUL-terminated after `size`) to the
 * adapter for its library. No C++ type crosses this header. */
#ifndef GF_MESH_IO_ADAPTER_H
#define GF_MESH_IO_ADAPTER_H

#include "gf/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* OBJ, PLY, OFF, STL through OpenMesh's readers, with an importer that
 * records vertices and faces exactly as stored (no welding, no dropped faces).
 * `name` is for messages; counts above max_elements fail with GF_ERR_LIMIT. */
gf_status mesh_openmesh_read(const void *data, size_t size, gf_mesh_format format,
                            const char *name, size_t max_elements, gf_mesh **out,
                            gf_error *err);

/* Draco .drc through Draco's decoder. */
gf_status mesh_draco_read(const void *data, size_t size, const char *name, size_t max_elements,
                         gf_mesh **out, gf_error *err);

#ifdef __cplusplus
}
#endif
#endif
