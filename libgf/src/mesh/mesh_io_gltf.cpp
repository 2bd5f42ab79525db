/* glTF 2.0 through tinygltf and Draco (mesh_io_gltf.h).
 *
 * tinygltf (Debian's libtinygltf-dev, the one glTF 2.0 loader Debian ships)
 * parses the JSON and its every object, property and extension into a Model;
 * this file copies what gf needs into gf_gltf_doc and nothing else. Left to
 * itself tinygltf reads external buffers and images from any path a URI
 * names, copies the whole GLB BIN chunk into every buffer without a URI and
 * refuses EXT_meshopt_compression's fallback buffers; so it gets JSON whose
 * buffers mesh_read_gltf.c has renamed ("gf-buffer-N", one byte long), file
 * callbacks that know only those names, and an image loader that keeps
 * nothing. The bytes themselves are read, bounded and checked in C.
 */
#include <tiny_gltf.h>

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "mesh_io_gltf.h"

namespace {

const char kPrefix[] = "gf-buffer-";

bool only_ours(const std::string &path) {
  return path.compare(0, sizeof kPrefix - 1, kPrefix) == 0 &&
         path.find('/') == std::string::npos;
}
bool fs_exists(const std::string &path, void *) { return only_ours(path); }
std::string fs_expand(const std::string &path, void *) { return path; }
bool fs_read(std::vector<unsigned char> *out, std::string *err, const std::string &path, void *) {
  if (!only_ours(path)) {
    if (err)
      *err = "refused";
    return false;
  }
  out->assign(1, 0);
  return true;
}
bool fs_write(std::string *err, const std::string &, const std::vector<unsigned char> &, void *) {
  if (err)
    *err = "refused";
  return false;
}
bool no_image(tinygltf::Image *, const int, std::string *, std::string *, int, int,
              const unsigned char *, int, void *) {
  return true;
}

char *dup(const std::string &s) {
  char *p = static_cast<char *>(std::malloc(s.size() + 1));
  if (!p)
    throw std::bad_alloc();
  std::memcpy(p, s.c_str(), s.size() + 1);
  return p;
}

template <class T> T *alloc(size_t n) {
  T *p = static_cast<T *>(std::calloc(n ? n : 1, sizeof(T)));
  if (!p)
    throw std::bad_alloc();
  return p;
}

long long int_of(const tinygltf::Value &v, const char *key, long long absent) {
  if (!v.IsObject() || !v.Has(key))
    return absent;
  const tinygltf::Value &x = v.Get(key);
  if (x.IsInt())
    return x.Get<int>();
  if (x.IsNumber()) {
    double d = x.GetNumberAsDouble();
    if (d >= 0 && d <= 9.0e15 && d == (double)(long long)d)
      return (long long)d;
  }
  return -2; /* present, not an integer: refused by the checks */
}

size_t size_of(const tinygltf::Value &v, const char *key) {
  long long n = int_of(v, key, 0);
  return n < 0 ? SIZE_MAX : size_t(n);
}

std::string string_of(const tinygltf::Value &v, const char *key) {
  if (!v.IsObject() || !v.Has(key) || !v.Get(key).IsString())
    return std::string();
  return v.Get(key).Get<std::string>();
}

void numbers_of(const tinygltf::Value &v, const char *key, double *out, int n) {
  if (!v.IsObject() || !v.Has(key))
    return;
  const tinygltf::Value &a = v.Get(key);
  if (!a.IsArray() || a.ArrayLen() != size_t(n))
    return;
  for (int i = 0; i < n; i++)
    if (a.Get(i).IsNumber())
      out[i] = a.Get(i).GetNumberAsDouble();
}

long long attribute(const std::map<std::string, int> &m, const char *key) {
  auto it = m.find(key);
  return it == m.end() ? -1 : it->second;
}

void fill(const tinygltf::Model &model, gf_gltf_doc *d) {
  d->buffer_count = model.buffers.size();

  d->view_count = model.bufferViews.size();
  d->views = alloc<gf_gltf_view>(d->view_count);
  for (size_t i = 0; i < d->view_count; i++) {
    const tinygltf::BufferView &v = model.bufferViews[i];
    gf_gltf_view &o = d->views[i];
    o.buffer = v.buffer;
    o.byte_offset = v.byteOffset;
    o.byte_length = v.byteLength;
    o.byte_stride = v.byteStride;
    auto ext = v.extensions.find("EXT_meshopt_compression");
    if (ext == v.extensions.end())
      ext = v.extensions.find("KHR_meshopt_compression");
    if (ext != v.extensions.end()) {
      const tinygltf::Value &e = ext->second;
      o.has_meshopt = 1;
      o.meshopt.buffer = int_of(e, "buffer", -1);
      o.meshopt.byte_offset = size_of(e, "byteOffset");
      o.meshopt.byte_length = size_of(e, "byteLength");
      o.meshopt.byte_stride = size_of(e, "byteStride");
      o.meshopt.count = size_of(e, "count");
      std::string mode = string_of(e, "mode"), filter = string_of(e, "filter");
      o.meshopt.mode = mode == "ATTRIBUTES" ? 0 : mode == "TRIANGLES" ? 1 : mode == "INDICES" ? 2 : -1;
      o.meshopt.filter = filter.empty() || filter == "NONE" ? 0
                         : filter == "OCTAHEDRAL"           ? 1
                         : filter == "QUATERNION"           ? 2
                         : filter == "EXPONENTIAL"          ? 3
                                                            : -1;
    }
  }

  d->accessor_count = model.accessors.size();
  d->accessors = alloc<gf_gltf_accessor>(d->accessor_count);
  for (size_t i = 0; i < d->accessor_count; i++) {
    const tinygltf::Accessor &a = model.accessors[i];
    gf_gltf_accessor &o = d->accessors[i];
    o.view = a.bufferView;
    o.byte_offset = a.byteOffset;
    o.component_type = a.componentType;
    o.normalized = a.normalized;
    o.count = a.count;
    switch (a.type) {
    case TINYGLTF_TYPE_SCALAR: o.components = 1; break;
    case TINYGLTF_TYPE_VEC2: o.components = 2; break;
    case TINYGLTF_TYPE_VEC3: o.components = 3; break;
    case TINYGLTF_TYPE_VEC4: o.components = 4; break;
    case TINYGLTF_TYPE_MAT2: o.components = 4; break;
    case TINYGLTF_TYPE_MAT3: o.components = 9; break;
    case TINYGLTF_TYPE_MAT4: o.components = 16; break;
    default: o.components = 0;
    }
    if (a.sparse.isSparse) {
      o.sparse_count = a.sparse.count;
      o.sparse_indices_view = a.sparse.indices.bufferView;
      o.sparse_indices_offset = a.sparse.indices.byteOffset;
      o.sparse_indices_type = a.sparse.indices.componentType;
      o.sparse_values_view = a.sparse.values.bufferView;
      o.sparse_values_offset = a.sparse.values.byteOffset;
      if (o.sparse_count <= 0)
        o.sparse_count = -1; /* refused by the checks */
    }
  }

  size_t np = 0;
  for (const tinygltf::Mesh &m : model.meshes)
    np += m.primitives.size();
  d->mesh_count = model.meshes.size();
  d->meshes = alloc<gf_gltf_mesh>(d->mesh_count);
  d->primitives = alloc<gf_gltf_primitive>(np);
  d->primitive_count = np;
  np = 0;
  for (size_t i = 0; i < d->mesh_count; i++) {
    const tinygltf::Mesh &m = model.meshes[i];
    d->meshes[i].name = m.name.empty() ? nullptr : dup(m.name);
    d->meshes[i].first_primitive = np;
    d->meshes[i].primitive_count = m.primitives.size();
    for (const tinygltf::Primitive &p : m.primitives) {
      gf_gltf_primitive &o = d->primitives[np++];
      o.mode = p.mode;
      o.indices = p.indices;
      o.material = p.material;
      o.position = attribute(p.attributes, "POSITION");
      o.normal = attribute(p.attributes, "NORMAL");
      o.texcoord = attribute(p.attributes, "TEXCOORD_0");
      o.color = attribute(p.attributes, "COLOR_0");
      auto ext = p.extensions.find("KHR_draco_mesh_compression");
      if (ext != p.extensions.end()) {
        const tinygltf::Value &e = ext->second;
        o.has_draco = 1;
        o.draco_view = int_of(e, "bufferView", -1);
        tinygltf::Value none;
        const tinygltf::Value &at = e.IsObject() && e.Has("attributes") ? e.Get("attributes") : none;
        o.draco_position = int_of(at, "POSITION", -1);
        o.draco_normal = int_of(at, "NORMAL", -1);
        o.draco_texcoord = int_of(at, "TEXCOORD_0", -1);
        o.draco_color = int_of(at, "COLOR_0", -1);
      }
    }
  }

  d->node_count = model.nodes.size();
  d->nodes = alloc<gf_gltf_node>(d->node_count);
  size_t nc = 0;
  for (const tinygltf::Node &n : model.nodes)
    nc += n.children.size();
  d->children = alloc<long long>(nc);
  d->children_count = nc;
  nc = 0;
  for (size_t i = 0; i < d->node_count; i++) {
    const tinygltf::Node &n = model.nodes[i];
    gf_gltf_node &o = d->nodes[i];
    o.name = n.name.empty() ? nullptr : dup(n.name);
    o.mesh = n.mesh;
    o.first_child = nc;
    o.child_count = n.children.size();
    for (int c : n.children)
      d->children[nc++] = c;
    o.scale[0] = o.scale[1] = o.scale[2] = 1;
    o.rotation[3] = 1;
    if (n.matrix.size() == 16) {
      o.has_matrix = 1;
      for (int k = 0; k < 16; k++)
        o.matrix[k] = n.matrix[k];
    }
    if (n.translation.size() == 3)
      for (int k = 0; k < 3; k++)
        o.translation[k] = n.translation[k];
    if (n.rotation.size() == 4)
      for (int k = 0; k < 4; k++)
        o.rotation[k] = n.rotation[k];
    if (n.scale.size() == 3)
      for (int k = 0; k < 3; k++)
        o.scale[k] = n.scale[k];
    o.has_instancing = n.extensions.count("EXT_mesh_gpu_instancing") ? 1 : 0;
  }

  d->scene_count = model.scenes.size();
  d->scenes = alloc<gf_gltf_scene>(d->scene_count);
  size_t ns = 0;
  for (const tinygltf::Scene &s : model.scenes)
    ns += s.nodes.size();
  d->scene_nodes = alloc<long long>(ns);
  d->scene_nodes_count = ns;
  ns = 0;
  for (size_t i = 0; i < d->scene_count; i++) {
    d->scenes[i].first_node = ns;
    d->scenes[i].node_count = model.scenes[i].nodes.size();
    for (int n : model.scenes[i].nodes)
      d->scene_nodes[ns++] = n;
  }
  d->default_scene = model.defaultScene;

  d->material_count = model.materials.size();
  d->materials = alloc<gf_gltf_material>(d->material_count);
  for (size_t i = 0; i < d->material_count; i++) {
    const tinygltf::TextureInfo &t = model.materials[i].pbrMetallicRoughness.baseColorTexture;
    gf_gltf_material &o = d->materials[i];
    o.base_texture = t.index >= 0 ? t.index : -1;
    o.base_texcoord = t.index >= 0 ? t.texCoord : -1;
    o.scale[0] = o.scale[1] = 1;
    const std::vector<double> &f = model.materials[i].pbrMetallicRoughness.baseColorFactor;
    o.bad_factor = f.size() != 4;
    for (size_t k = 0; k < 4; k++)
      o.base_factor[k] = f.size() == 4 ? f[k] : 1;
    auto ext = t.extensions.find("KHR_texture_transform");
    if (t.index >= 0 && ext != t.extensions.end() && ext->second.IsObject()) {
      const tinygltf::Value &e = ext->second;
      o.has_transform = 1;
      numbers_of(e, "offset", o.offset, 2);
      numbers_of(e, "scale", o.scale, 2);
      if (e.Has("rotation") && e.Get("rotation").IsNumber())
        o.rotation = e.Get("rotation").GetNumberAsDouble();
      long long tc = int_of(e, "texCoord", -1);
      if (tc != -1)
        o.base_texcoord = tc;
    }
  }

  d->extensions_used_count = model.extensionsUsed.size();
  d->extensions_used = alloc<char *>(d->extensions_used_count);
  for (size_t i = 0; i < d->extensions_used_count; i++)
    d->extensions_used[i] = dup(model.extensionsUsed[i]);
  d->extensions_required_count = model.extensionsRequired.size();
  d->extensions_required = alloc<char *>(d->extensions_required_count);
  for (size_t i = 0; i < d->extensions_required_count; i++)
    d->extensions_required[i] = dup(model.extensionsRequired[i]);
  d->image_count = model.images.size();
  d->texture_count = model.textures.size();
  d->texture_sources = alloc<long long>(d->texture_count);
  for (size_t i = 0; i < d->texture_count; i++)
    d->texture_sources[i] = model.textures[i].source;
}

std::string first_line(const std::string &s) {
  std::string line = s.substr(0, s.find('\n'));
  while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
    line.pop_back();
  if (line.size() > 300)
    line.resize(300);
  return line.empty() ? std::string("invalid glTF") : line;
}

} // namespace

extern "C" void mesh_gltf_doc_free(gf_gltf_doc *d) {
  if (!d)
    return;
  for (size_t i = 0; d->meshes && i < d->mesh_count; i++)
    std::free(d->meshes[i].name);
  for (size_t i = 0; d->nodes && i < d->node_count; i++)
    std::free(d->nodes[i].name);
  for (size_t i = 0; d->extensions_used && i < d->extensions_used_count; i++)
    std::free(d->extensions_used[i]);
  for (size_t i = 0; d->extensions_required && i < d->extensions_required_count; i++)
    std::free(d->extensions_required[i]);
  std::free(d->extensions_used);
  std::free(d->extensions_required);
  std::free(d->views);
  std::free(d->accessors);
  std::free(d->primitives);
  std::free(d->meshes);
  std::free(d->nodes);
  std::free(d->children);
  std::free(d->scenes);
  std::free(d->scene_nodes);
  std::free(d->materials);
  std::free(d->texture_sources);
  std::free(d);
}

extern "C" gf_status mesh_tinygltf_parse(const char *json, size_t size, const char *name,
                                        gf_gltf_doc **out, gf_error *err) {
  *out = nullptr;
  gf_gltf_doc *d = nullptr;
  try {
    tinygltf::TinyGLTF loader;
    tinygltf::FsCallbacks fs = {fs_exists, fs_expand, fs_read, fs_write, nullptr};
    loader.SetFsCallbacks(fs);
    loader.SetImageLoader(no_image, nullptr);
    tinygltf::Model model;
    std::string error, warning;
    if (size > 0xffffffffu)
      return gf_error_set(err, GF_ERR_LIMIT, "%s: the JSON is larger than 4 GiB", name);
    if (!loader.LoadASCIIFromString(&model, &error, &warning, json, unsigned(size), "",
                                    tinygltf::REQUIRE_VERSION))
      return gf_error_set(err, GF_ERR_FORMAT, "%s: %s", name, first_line(error).c_str());
    d = alloc<gf_gltf_doc>(1);
    fill(model, d);
    *out = d;
    return GF_OK;
  } catch (const std::bad_alloc &) {
    mesh_gltf_doc_free(d);
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory parsing the glTF JSON", name);
  } catch (...) {
    mesh_gltf_doc_free(d);
    return gf_error_set(err, GF_ERR_FORMAT, "%s: the glTF parser failed", name);
  }
}

extern "C" void mesh_gltf_draco_free(gf_gltf_draco *d) {
  if (!d)
    return;
  std::free(d->position);
  std::free(d->normal);
  std::free(d->texcoord);
  std::free(d->color);
  std::free(d->faces);
  std::memset(d, 0, sizeof *d);
}

extern "C" gf_status mesh_gltf_draco_decode(const void *data, size_t size, const char *name,
                                           const char *where, const long long ids[4],
                                           size_t max_elements, gf_gltf_draco *out,
                                           gf_error *err) {
  std::memset(out, 0, sizeof *out);
  try {
    draco::DecoderBuffer buffer;
    buffer.Init(static_cast<const char *>(data), size);
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok() || type.value() != draco::TRIANGULAR_MESH)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: %s: not a Draco triangle mesh", name, where);
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok() || !decoded.value())
      return gf_error_set(err, GF_ERR_FORMAT, "%s: %s: Draco decoder: %s", name, where,
                          decoded.ok() ? "no mesh" : decoded.status().error_msg());
    std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    size_t np = mesh->num_points(), nf = mesh->num_faces();
    if (np > max_elements || nf > max_elements)
      return gf_error_set(err, GF_ERR_LIMIT, "%s: %s: %zu points and %zu faces exceed the limit of %zu",
                          name, where, np, nf, max_elements);
    static const char *const what[4] = {"POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0"};
    static const int comps[4] = {3, 3, 2, 4};
    float **dst[4] = {&out->position, &out->normal, &out->texcoord, &out->color};
    for (int a = 0; a < 4; a++) {
      if (ids[a] < 0)
        continue;
      const draco::PointAttribute *att =
          ids[a] <= 0x7fffffff ? mesh->GetAttributeByUniqueId(uint32_t(ids[a])) : nullptr;
      if (!att || att->num_components() < 1 || att->num_components() > 4) {
        mesh_gltf_draco_free(out);
        return gf_error_set(err, GF_ERR_FORMAT, "%s: %s: no Draco attribute with id %lld for %s",
                            name, where, ids[a], what[a]);
      }
      float *v = alloc<float>(np * size_t(comps[a]));
      *dst[a] = v;
      for (draco::PointIndex p(0); p < mesh->num_points(); ++p) {
        float value[4] = {0, 0, 0, 1};
        if (!att->ConvertValue<float>(att->mapped_index(p), int8_t(att->num_components()), value)) {
          mesh_gltf_draco_free(out);
          return gf_error_set(err, GF_ERR_FORMAT, "%s: %s: Draco %s of point %u cannot be read",
                              name, where, what[a], p.value());
        }
        if (a == 3 && att->num_components() == 3)
          value[3] = 1;
        std::memcpy(v + size_t(p.value()) * size_t(comps[a]), value, sizeof(float) * size_t(comps[a]));
      }
    }
    out->faces = alloc<uint32_t>(3 * nf);
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
      for (int c = 0; c < 3; c++)
        out->faces[3 * size_t(f.value()) + size_t(c)] = mesh->face(f)[c].value();
    out->point_count = np;
    out->face_count = nf;
    return GF_OK;
  } catch (const std::bad_alloc &) {
    mesh_gltf_draco_free(out);
    return gf_error_set(err, GF_ERR_NOMEM, "%s: %s: out of memory decoding Draco data", name, where);
  } catch (...) {
    mesh_gltf_draco_free(out);
    return gf_error_set(err, GF_ERR_FORMAT, "%s: %s: the Draco decoder failed", name, where);
  }
}
