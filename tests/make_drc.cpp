/* Writes the Draco test files at test time (Debian's libdraco-dev has the
 * library but not the draco_encoder tool): make_drc DIR writes
 *   DIR/grid.drc    a 4 x 4 grid of quads (25 vertices, 32 triangles) in the
 *                   unit square at z = 0, uv = (x, y), unquantized;
 *   DIR/seam.drc    two triangles sharing an edge whose two vertices carry a
 *                   different uv in each triangle (4 vertices, 2 uv conflicts);
 *   DIR/points.drc  a point cloud of 10 points, which the reader must refuse.
 * Draco is C++ only, hence this one C++ file among the C tests. */
#include <draco/compression/encode.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <draco/point_cloud/point_cloud_builder.h>

#include <cstdio>
#include <memory>
#include <string>

static bool save(const std::string &path, const draco::EncoderBuffer &buf) {
  FILE *f = std::fopen(path.c_str(), "wb");
  if (!f)
    return false;
  bool ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  return std::fclose(f) == 0 && ok;
}

static bool encode_mesh(const draco::Mesh &mesh, const std::string &path) {
  draco::Encoder enc;
  /* No quantization: positions and uv come back bit-exact. */
  enc.SetSpeedOptions(10, 10);
  draco::EncoderBuffer buf;
  draco::Status s = enc.EncodeMeshToBuffer(mesh, &buf);
  if (!s.ok()) {
    std::fprintf(stderr, "make_drc: %s: %s\n", path.c_str(), s.error_msg());
    return false;
  }
  return save(path, buf);
}

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_drc DIR\n");
    return 2;
  }
  std::string dir = argv[1];
  const int n = 4;

  draco::TriangleSoupMeshBuilder grid;
  grid.Start(2 * n * n);
  int pos = grid.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  int tex = grid.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  int face = 0;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      float p[4][3], t[4][2];
      int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
      for (int k = 0; k < 4; k++) {
        p[k][0] = t[k][0] = float(i + di[k]) / n;
        p[k][1] = t[k][1] = float(j + dj[k]) / n;
        p[k][2] = 0;
      }
      const int tris[2][3] = {{0, 1, 2}, {0, 2, 3}};
      for (const auto &tri : tris) {
        draco::FaceIndex f(face++);
        grid.SetAttributeValuesForFace(pos, f, p[tri[0]], p[tri[1]], p[tri[2]]);
        grid.SetAttributeValuesForFace(tex, f, t[tri[0]], t[tri[1]], t[tri[2]]);
      }
    }
  std::unique_ptr<draco::Mesh> grid_mesh = grid.Finalize();
  if (!grid_mesh || !encode_mesh(*grid_mesh, dir + "/grid.drc"))
    return 1;

  /* The shared edge (0,0,0)-(1,1,0) has uv 0 in one triangle, 0.5 in the other. */
  draco::TriangleSoupMeshBuilder seam;
  seam.Start(2);
  pos = seam.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  tex = seam.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  const float a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {1, 1, 0}, d[3] = {0, 1, 0};
  const float t0[2] = {0, 0}, t1[2] = {0.25f, 0.25f}, t2[2] = {0.5f, 0.5f};
  seam.SetAttributeValuesForFace(pos, draco::FaceIndex(0), a, b, c);
  seam.SetAttributeValuesForFace(tex, draco::FaceIndex(0), t0, t1, t0);
  seam.SetAttributeValuesForFace(pos, draco::FaceIndex(1), a, c, d);
  seam.SetAttributeValuesForFace(tex, draco::FaceIndex(1), t2, t2, t1);
  std::unique_ptr<draco::Mesh> seam_mesh = seam.Finalize();
  if (!seam_mesh || !encode_mesh(*seam_mesh, dir + "/seam.drc"))
    return 1;

  draco::PointCloudBuilder points;
  points.Start(10);
  pos = points.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (int i = 0; i < 10; i++) {
    float p[3] = {float(i), float(i * i), 0};
    points.SetAttributeValueForPoint(pos, draco::PointIndex(i), p);
  }
  std::unique_ptr<draco::PointCloud> cloud = points.Finalize(false);
  if (!cloud)
    return 1;
  draco::Encoder enc;
  draco::EncoderBuffer buf;
  if (!enc.EncodePointCloudToBuffer(*cloud, &buf).ok() || !save(dir + "/points.drc", buf))
    return 1;
  return 0;
}
