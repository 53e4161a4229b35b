// Scan-order triangulation (thesis 6.5.3, Fig. 6.28); see triangulation.h.
#include "coop_mapping/rosi/triangulation.h"

#include <algorithm>
#include <cmath>

namespace coop_mapping {
namespace rosi {

Mesh triangulate(const RangeImage& img, const TriangulationConfig& config) {
  Mesh mesh;
  if (img.rows < 2 || img.cols < 2) return mesh;
  mesh.triangles.reserve(static_cast<size_t>(img.rows - 1) * (img.cols - 1) * 2);
  const float base = static_cast<float>(config.jump_base);
  const float factor = static_cast<float>(config.jump_factor);
  auto ok = [&](size_t a, size_t b) {
    const float ra = img.ranges[a], rb = img.ranges[b];
    return std::abs(ra - rb) <= base + factor * std::min(ra, rb);
  };
  const float dalpha = img.col_alpha[1] - img.col_alpha[0];
  for (int r = 0; r + 1 < img.rows; ++r) {
    const double dbeta = img.row_beta[r + 1] - img.row_beta[r];
    for (int c = 0; c + 1 < img.cols; ++c) {
      // Side of the middle point k: the sign of sin(alpha) at the quad's centre decides
      // whether the vertex order is exchanged (Fig. 6.28).
      const double amid = 0.5 * (img.col_alpha[c] + img.col_alpha[c + 1]);
      const bool swap = std::sin(amid) * dalpha * dbeta > 0.0;
      const size_t a = img.index(r, c), b = img.index(r, c + 1);
      const size_t cc = img.index(r + 1, c), d = img.index(r + 1, c + 1);
      const bool va = img.valid[a], vb = img.valid[b], vc = img.valid[cc], vd = img.valid[d];
      const bool bc = vb && vc && ok(b, cc);
      if (va && vb && vc && bc && ok(a, b) && ok(a, cc)) {
        if (swap)
          mesh.triangles.push_back(
              {static_cast<uint32_t>(a), static_cast<uint32_t>(cc), static_cast<uint32_t>(b)});
        else
          mesh.triangles.push_back(
              {static_cast<uint32_t>(a), static_cast<uint32_t>(b), static_cast<uint32_t>(cc)});
      }
      if (vb && vd && vc && bc && ok(b, d) && ok(d, cc)) {
        if (swap)
          mesh.triangles.push_back(
              {static_cast<uint32_t>(b), static_cast<uint32_t>(cc), static_cast<uint32_t>(d)});
        else
          mesh.triangles.push_back(
              {static_cast<uint32_t>(b), static_cast<uint32_t>(d), static_cast<uint32_t>(cc)});
      }
    }
  }
  return mesh;
}

Eigen::Vector3f triangleNormal(const RangeImage& img, const std::array<uint32_t, 3>& t) {
  const Eigen::Vector3f& a = img.points[t[0]];
  return (img.points[t[1]] - a).cross(img.points[t[2]] - a);
}

void triangleListData(const RangeImage& img, const Mesh& mesh,
                      std::vector<Eigen::Vector3f>* vertices,
                      std::vector<Eigen::Vector3f>* colours) {
  vertices->clear();
  colours->clear();
  vertices->reserve(mesh.triangles.size() * 3);
  colours->reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    for (uint32_t k : t) {
      vertices->push_back(img.points[k]);
      const auto& c = img.rgb[k];
      colours->emplace_back(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f);
    }
  }
}

}  // namespace rosi
}  // namespace coop_mapping
