/* OBJ, PLY, OFF and STL through OpenMesh 9's readers (mesh_io_adapter.h).
 *
 * mesh_io.c has already validated the file and handed us input OpenMesh is
 * known to read correctly (see the scan notes there); here OpenMesh parses it
 * into our own importer. OpenMesh's ImporterT builds a half-edge mesh, which
 * drops or duplicates faces around non-manifold vertices and edges; this
 * importer instead records every vertex and face exactly as the reader hands
 * them over, with polygons split into fans and attributes kept per vertex.
 *
 * OpenMesh's readers are singletons with state (header flags, element lists),
 * and its log streams are global, so every read holds one lock. Nothing C++
 * crosses the boundary: every exception is caught and becomes a gf_status.
 */
#include <OpenMesh/Core/IO/Options.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/IO/reader/OBJReader.hh>
#include <OpenMesh/Core/IO/reader/OFFReader.hh>
#include <OpenMesh/Core/IO/reader/PLYReader.hh>
#include <OpenMesh/Core/IO/reader/STLReader.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cstdint>
#include <cstring>
#include <iostream>
#include <mutex>
#include <new>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

#include "mesh_io_adapter.h"

namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;
using OpenMesh::IO::BaseImporter;

/* A read-only, seekable stream over the caller's buffer: the OBJ reader makes
 * two passes and the PLY reader seeks back after its header, so a plain
 * streambuf without seeking would not do, and a std::string copy would double
 * the memory. */
class MemoryBuffer : public std::streambuf {
public:
  MemoryBuffer(const char *data, size_t size) {
    char *p = const_cast<char *>(data); /* never written: no overflow/putback */
    setg(p, p, p + size);
  }

protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                   std::ios_base::openmode which) override {
    if (!(which & std::ios_base::in))
      return pos_type(off_type(-1));
    off_type base = dir == std::ios_base::beg   ? 0
                    : dir == std::ios_base::cur ? off_type(gptr() - eback())
                                                : off_type(egptr() - eback());
    off_type target = base + off;
    if (target < 0 || target > off_type(egptr() - eback()))
      return pos_type(off_type(-1));
    setg(eback(), eback() + target, egptr());
    return pos_type(target);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }
};

/* Discards what OpenMesh writes to std::cerr directly (a few paths bypass
 * omerr). mesh_io.c's validation keeps OpenMesh off those paths; this is the
 * second line of defence, so that libgf never prints. */
class NullBuffer : public std::streambuf {
protected:
  int overflow(int c) override {
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char *, std::streamsize n) override {
    return n;
  }
};

struct ReadError : std::runtime_error {
  gf_status status;
  ReadError(gf_status s, const std::string &what) : std::runtime_error(what), status(s) {}
};

class RecordingImporter : public BaseImporter {
public:
  explicit RecordingImporter(size_t max_elements) : max_elements_(max_elements) {}

  std::vector<double> positions;
  std::vector<uint32_t> triangles;
  std::vector<float> uv, normals, colors;
  std::vector<unsigned char> uv_set, normal_set, color_set;
  bool has_uv = false, has_normals = false, has_colors = false;
  size_t uv_conflicts = 0;
  size_t polygons = 0;

  size_t vertex_count() const {
    return positions.size() / 3;
  }

  VertexHandle add_vertex(const OpenMesh::Vec3f &p) override {
    return push_vertex(p[0], p[1], p[2]);
  }
  VertexHandle add_vertex(const OpenMesh::Vec3d &p) override {
    return push_vertex(p[0], p[1], p[2]);
  }
  VertexHandle add_vertex() override {
    return push_vertex(0, 0, 0);
  }

  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override {
    return HalfedgeHandle();
  }

  FaceHandle add_face(const VHandles &corners) override {
    size_t n = corners.size(), nv = vertex_count();
    if (n < 3)
      throw ReadError(GF_ERR_FORMAT, "a face with fewer than 3 vertices");
    for (const VertexHandle &vh : corners)
      if (vh.idx() < 0 || size_t(vh.idx()) >= nv)
        throw ReadError(GF_ERR_FORMAT, "face " + std::to_string(polygons + 1) + " names vertex " +
                                           std::to_string(vh.idx()) + " of " + std::to_string(nv));
    if (triangles.size() / 3 + (n - 2) > max_elements_)
      throw ReadError(GF_ERR_LIMIT, "more than " + std::to_string(max_elements_) + " faces");
    /* A fan from the first corner: the split the OBJ, PLY and OFF specs
     * imply for the convex polygons they describe. */
    for (size_t k = 1; k + 1 < n; k++) {
      triangles.push_back(uint32_t(corners[0].idx()));
      triangles.push_back(uint32_t(corners[k].idx()));
      triangles.push_back(uint32_t(corners[k + 1].idx()));
    }
    return FaceHandle(int(polygons++));
  }
  FaceHandle add_face(HalfedgeHandle) override {
    return FaceHandle();
  }

  /* Per-corner texture coordinates arrive through set_texcoord(vertex, uv)
   * as well (we do not ask for FaceTexCoord), so these are not needed. */
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec2f> &) override {
  }
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec3f> &) override {
  }
  void set_face_texindex(FaceHandle, int) override {}

  void set_point(VertexHandle vh, const OpenMesh::Vec3f &p) override {
    if (!valid(vh))
      return;
    double *d = &positions[3 * size_t(vh.idx())];
    d[0] = p[0], d[1] = p[1], d[2] = p[2];
  }
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}

  void set_normal(VertexHandle vh, const OpenMesh::Vec3f &n) override {
    set_first(vh, normals, normal_set, has_normals, 3, n.data(), nullptr);
  }
  void set_normal(VertexHandle vh, const OpenMesh::Vec3d &n) override {
    set_normal(vh, OpenMesh::Vec3f(float(n[0]), float(n[1]), float(n[2])));
  }

  void set_color(VertexHandle vh, const OpenMesh::Vec3uc &c) override {
    float f[3] = {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f};
    set_first(vh, colors, color_set, has_colors, 3, f, nullptr);
  }
  void set_color(VertexHandle vh, const OpenMesh::Vec4uc &c) override {
    set_color(vh, OpenMesh::Vec3uc(c[0], c[1], c[2]));
  }
  void set_color(VertexHandle vh, const OpenMesh::Vec3f &c) override {
    set_first(vh, colors, color_set, has_colors, 3, c.data(), nullptr);
  }
  void set_color(VertexHandle vh, const OpenMesh::Vec4f &c) override {
    set_color(vh, OpenMesh::Vec3f(c[0], c[1], c[2]));
  }

  /* OBJ calls this once per face corner ("f v/vt"): a vertex on a texture
   * seam gets several values. The first is kept and the vertex is counted
   * once in uv_conflicts. */
  void set_texcoord(VertexHandle vh, const OpenMesh::Vec2f &t) override {
    set_first(vh, uv, uv_set, has_uv, 2, t.data(), &uv_conflicts);
  }
  void set_texcoord(VertexHandle, const OpenMesh::Vec3f &) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f &) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f &) override {}
  void request_face_texcoords2D() override {}

  void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo &) override {}
  void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo &) override {}
  void set_status(EdgeHandle, const OpenMesh::Attributes::StatusInfo &) override {}
  void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo &) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3uc &) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4uc &) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3f &) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4f &) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3f &) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d &) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc &) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc &) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3f &) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f &) override {}
  void add_texture_information(int, std::string) override {}

  /* No kernel: the PLY reader would store custom properties through it, and
   * mesh_io.c never hands it a file with any. */
  OpenMesh::BaseKernel *kernel() override {
    return nullptr;
  }

  /* The readers pass header counts here. They were checked against the file
   * size and max_elements before, but reserve() is only a hint: cap it so a
   * count can never turn into a large allocation on its own. */
  void reserve(unsigned int nv, unsigned int, unsigned int nf) override {
    size_t v = nv < max_elements_ ? nv : max_elements_;
    size_t f = nf < max_elements_ ? nf : max_elements_;
    if (v > (1u << 20))
      v = 1u << 20;
    if (f > (1u << 20))
      f = 1u << 20;
    positions.reserve(3 * v);
    triangles.reserve(3 * f);
  }

  size_t n_vertices() const override {
    return vertex_count();
  }
  size_t n_faces() const override {
    return polygons;
  }
  size_t n_edges() const override {
    return 0;
  }

private:
  size_t max_elements_;

  bool valid(VertexHandle vh) const {
    return vh.idx() >= 0 && size_t(vh.idx()) < vertex_count();
  }

  VertexHandle push_vertex(double x, double y, double z) {
    if (vertex_count() >= max_elements_)
      throw ReadError(GF_ERR_LIMIT, "more than " + std::to_string(max_elements_) + " vertices");
    if (vertex_count() >= size_t(INT32_MAX))
      throw ReadError(GF_ERR_LIMIT, "more vertices than OpenMesh can index");
    positions.push_back(x);
    positions.push_back(y);
    positions.push_back(z);
    return VertexHandle(int(vertex_count() - 1));
  }

  /* Stores a per-vertex attribute the first time a vertex gets it; a later,
   * different value is a conflict (counted once per vertex when `conflicts`
   * is given). Arrays grow lazily, so a file without the attribute costs
   * nothing. */
  void set_first(VertexHandle vh, std::vector<float> &values, std::vector<unsigned char> &set,
                 bool &present, int k, const float *v, size_t *conflicts) {
    if (!valid(vh))
      return;
    size_t i = size_t(vh.idx());
    if (set.size() < vertex_count()) {
      set.resize(vertex_count(), 0);
      values.resize(size_t(k) * vertex_count(), 0.0f);
    }
    present = true;
    float *dst = &values[size_t(k) * i];
    if (!set[i]) {
      std::memcpy(dst, v, sizeof(float) * size_t(k));
      set[i] = 1;
    } else if (set[i] == 1 && std::memcmp(dst, v, sizeof(float) * size_t(k)) != 0) {
      if (conflicts)
        (*conflicts)++;
      set[i] = 2; /* count each vertex once */
    }
  }
};

std::mutex openmesh_lock;

const char *format_label(gf_mesh_format f) {
  switch (f) {
  case GF_MESH_FORMAT_OBJ: return "OBJ";
  case GF_MESH_FORMAT_PLY: return "PLY";
  case GF_MESH_FORMAT_OFF: return "OFF";
  case GF_MESH_FORMAT_STL: return "STL";
  default: return "mesh";
  }
}

/* Moves the importer's arrays into a gf_mesh. */
gf_status build_mesh(RecordingImporter &imp, gf_mesh **out, gf_error *err) {
  size_t nv = imp.vertex_count(), nf = imp.triangles.size() / 3;
  unsigned attr = (imp.has_uv ? GF_MESH_UV : 0) | (imp.has_normals ? GF_MESH_NORMAL : 0) |
                  (imp.has_colors ? GF_MESH_COLOR : 0);
  gf_status s = gf_mesh_create(nv, nf, attr, out, err);
  if (s != GF_OK)
    return s;
  gf_mesh *m = *out;
  if (nv)
    std::memcpy(m->positions, imp.positions.data(), nv * 3 * sizeof(double));
  if (nf)
    std::memcpy(m->faces, imp.triangles.data(), nf * 3 * sizeof(uint32_t));
  /* Attribute arrays may be shorter than nv when the last vertices never got
   * a value; those keep the zeros gf_mesh_create gave them. */
  if (m->uv)
    for (size_t i = 0; i < imp.uv.size(); i++)
      m->uv[i] = imp.uv[i];
  if (m->normals)
    std::memcpy(m->normals, imp.normals.data(), imp.normals.size() * sizeof(float));
  if (m->colors)
    std::memcpy(m->colors, imp.colors.data(), imp.colors.size() * sizeof(float));
  m->uv_conflicts = imp.uv_conflicts;
  return GF_OK;
}

} // namespace

extern "C" gf_status mesh_openmesh_read(const void *data, size_t size, gf_mesh_format format,
                                       const char *name, size_t max_elements, gf_mesh **out,
                                       gf_error *err) {
  *out = nullptr;
  const char *label = format_label(format);
  try {
    RecordingImporter imp(max_elements);
    bool ok = false;
    {
      std::lock_guard<std::mutex> guard(openmesh_lock);
      ::omlog().disable();
      ::omout().disable();
      ::omerr().disable();
      NullBuffer null;
      std::streambuf *saved = std::cerr.rdbuf(&null);
      struct Restore {
        std::streambuf *saved;
        ~Restore() {
          std::cerr.rdbuf(saved);
        }
      } restore{saved};

      MemoryBuffer buffer(static_cast<const char *>(data), size);
      std::istream in(&buffer);
      OpenMesh::IO::Options opt;
      switch (format) {
      case GF_MESH_FORMAT_OBJ:
        /* Vertex attributes only: per-corner texcoords then come through
         * set_texcoord(vertex), and FaceTexCoord would only duplicate them. */
        opt = OpenMesh::IO::Options::VertexTexCoord | OpenMesh::IO::Options::VertexNormal |
              OpenMesh::IO::Options::VertexColor;
        ok = OpenMesh::IO::OBJReader().read(in, imp, opt);
        break;
      case GF_MESH_FORMAT_PLY:
        opt = OpenMesh::IO::Options::VertexTexCoord | OpenMesh::IO::Options::VertexNormal |
              OpenMesh::IO::Options::VertexColor;
        ok = OpenMesh::IO::PLYReader().read(in, imp, opt);
        break;
      case GF_MESH_FORMAT_OFF: ok = OpenMesh::IO::OFFReader().read(in, imp, opt); break;
      case GF_MESH_FORMAT_STL:
        /* mesh_io.c always hands over binary STL (ASCII is converted). */
        opt = OpenMesh::IO::Options::Binary;
        ok = OpenMesh::IO::STLReader().read(in, imp, opt);
        break;
      default:
        return gf_error_set(err, GF_ERR_INTERNAL, "%s: no OpenMesh reader for this format", name);
      }
    }
    if (!ok)
      return gf_error_set(err, GF_ERR_FORMAT, "%s: OpenMesh's %s reader rejected the file", name,
                          label);
    return build_mesh(imp, out, err);
  } catch (const ReadError &e) {
    return gf_error_set(err, e.status, "%s: %s", name, e.what());
  } catch (const std::bad_alloc &) {
    return gf_error_set(err, GF_ERR_NOMEM, "%s: out of memory reading the %s file", name, label);
  } catch (const std::exception &e) {
    return gf_error_set(err, GF_ERR_FORMAT, "%s: %s reader failed: %s", name, label, e.what());
  } catch (...) {
    return gf_error_set(err, GF_ERR_INTERNAL, "%s: %s reader failed", name, label);
  }
}
