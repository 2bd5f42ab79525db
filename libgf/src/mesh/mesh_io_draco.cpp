/* Draco .drc through Draco's decoder (mesh_io_adapter.h).
 *
 * Draco stores "points": one per distinct combination of attribute values, so
 * a vertex on a texture seam is several points sharing one position. gf's
 * vertices are the position attribute's distinct values (merged with Draco's
 * DeduplicateAttributeValues), and faces are mapped from points to those
 * values, so the connectivity follows positions, as for OBJ. Other attributes
 * are taken per vertex from the first point that carries it; a differing uv
 * on a later point counts in uv_conflicts.
 */
#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

#include "mesh_io_adapter.h"

namespace {

/* Reads attribute `att` of every point into per-vertex slots (k floats each);
 * the first point to reach a vertex wins. Returns the number of vertices that
 * saw a second, different value. */
size_t gather(const draco::Mesh &mesh, const draco::PointAttribute &pos,
              const draco::PointAttribute &att, int k, std::vector<float> &out) {
  size_t nv = pos.size();
  out.assign(nv * size_t(k), 0.0f);
  std::vector<unsigned char> state(nv, 0);
  size_t conflicts = 0;
  float value[4];
  for (draco::PointIndex p(0); p < mesh.num_points(); ++p) {
    uint32_t v = pos.mapped_index(p).value();
    if (v >= nv)
      continue;
    if (!att.ConvertValue<float>(att.mapped_index(p), int8_t(k), value))
      continue;
    float *dst = &out[size_t(v) * size_t(k)];
    if (!state[v]) {
      std::memcpy(dst, value, sizeof(float) * size_t(k));
      state[v] = 1;
    } else if (state[v] == 1 && std::memcmp(dst, value, sizeof(float) * size_t(k)) != 0) {
      state[v] = 2;
      conflicts++;
    }
  }
  return conflicts;
}

} // namespace

extern "C" gf_status mesh_draco_read(const void *data, size_t size, const char *name,
                                    size_t max_elements, gf_mesh **out, gf_error *err) {
  *out = nullptr;
  try {
    draco::DecoderBuffer buffer;
    buffer.Init(static_cast<const char *>(data), size);
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok())
      return gf_error_set(err, GF_ERR_FORMAT, "%s: not a Draco file: %s", name,
                          type.status().error_msg());
    if (type.value() == draco::POINT_CLOUD)
      return gf_error_set(err, GF_ERR_UNSUPPORTED, "%s: a Draco point cloud, not a triangle mesh",
                          name);
    if (type.value() != draco::TRIANGULAR_MESH)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: unknown Draco geometry type %d", name,
                          int(type.value()));

    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok())
      return gf_error_set(err, GF_ERR_FORMAT, "%s: Draco decoder: %s", name,
                          decoded.status().error_msg());
    std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    if (!mesh)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: Draco decoder returned no mesh", name);
    /* The decoder may give every point its own copy of a position (it does
     * for points split by a uv seam); merging equal values, as Draco's own
     * loaders do before encoding, makes the connectivity follow positions. */
    if (!mesh->DeduplicateAttributeValues())
      return gf_error_set(err, GF_ERR_FORMAT, "%s: Draco attribute values cannot be merged", name);

    const draco::PointAttribute *pos = mesh->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!pos)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: Draco mesh has no positions", name);
    if (pos->num_components() < 2 || pos->num_components() > 4)
      return gf_error_set(err, GF_ERR_UNSUPPORTED, "%s: Draco positions have %d components", name,
                          int(pos->num_components()));
    size_t nv = pos->size(), nf = mesh->num_faces();
    if (nv > max_elements || nf > max_elements)
      return gf_error_set(err, GF_ERR_LIMIT,
                          "%s: %zu vertices and %zu faces exceed the limit of %zu", name, nv, nf,
                          max_elements);

    const draco::PointAttribute *tex = mesh->GetNamedAttribute(draco::GeometryAttribute::TEX_COORD);
    const draco::PointAttribute *nrm = mesh->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
    const draco::PointAttribute *col = mesh->GetNamedAttribute(draco::GeometryAttribute::COLOR);
    unsigned attr = (tex ? GF_MESH_UV : 0) | (nrm ? GF_MESH_NORMAL : 0) | (col ? GF_MESH_COLOR : 0);
    gf_mesh *m = nullptr;
    gf_status s = gf_mesh_create(nv, nf, attr, &m, err);
    if (s != GF_OK) {
      if (err)
        gf_error_prefix(err, name);
      return s;
    }

    float p[4] = {0, 0, 0, 0};
    for (uint32_t v = 0; v < nv; v++) {
      if (!pos->ConvertValue<float>(draco::AttributeValueIndex(v), 3, p)) {
        gf_mesh_free(m);
        return gf_error_set(err, GF_ERR_FORMAT, "%s: Draco position %u cannot be read", name, v);
      }
      for (int k = 0; k < 3; k++)
        m->positions[3 * size_t(v) + k] = p[k];
    }
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
      const draco::Mesh::Face &face = mesh->face(f);
      for (int c = 0; c < 3; c++) {
        if (face[c].value() >= mesh->num_points()) {
          gf_mesh_free(m);
          return gf_error_set(err, GF_ERR_FORMAT, "%s: Draco face %u names point %u of %u", name,
                              f.value(), face[c].value(), mesh->num_points());
        }
        uint32_t v = pos->mapped_index(face[c]).value();
        if (v >= nv) {
          gf_mesh_free(m);
          return gf_error_set(err, GF_ERR_FORMAT, "%s: Draco point %u has no position", name,
                              face[c].value());
        }
        m->faces[3 * size_t(f.value()) + c] = v;
      }
    }

    std::vector<float> values;
    if (tex) {
      m->uv_conflicts = gather(*mesh, *pos, *tex, 2, values);
      for (size_t i = 0; i < 2 * nv; i++)
        m->uv[i] = values[i];
    }
    if (nrm) {
      gather(*mesh, *pos, *nrm, 3, values);
      std::memcpy(m->normals, values.data(), 3 * nv * sizeof(float));
    }
    if (col) {
      gather(*mesh, *pos, *col, 3, values);
      std::memcpy(m->colors, values.data(), 3 * nv * sizeof(float));
    }
    *out = m;
    return GF_OK;
  } catch (const std::bad_alloc &) {
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory decoding the Draco file", name);
  } catch (...) {
    return gf_error_set(err, GF_ERR_FORMAT, "%s: the Draco decoder failed", name);
  }
}
