// Triangulation of the range image from the scan order (thesis 6.5.3, Fig. 6.28), mesh export
// (PLY) and rviz TRIANGLE_LIST data.
//
// Each quad of neighbouring points (i, L), (i+1, L), (i, L+1), (i+1, L+1) of scan rows L, L+1
// gives two triangles. A scan line passes through the rotation axis (its middle point k,
// alpha = 0), and on the two sides of k the rotation moves the points in opposite senses
// relative to the point order; with one vertex order for all triangles, the normals of one
// half would point away from the scanner. As the thesis describes, the order is exchanged on
// one side of k: the normal of (P_{i,L}, P_{i+1,L}, P_{i,L+1}) is proportional to
// sign(sin(alpha) * d_alpha * d_beta) times the outward direction, so that side takes the
// order (P_{i,L}, P_{i,L+1}, P_{i+1,L}). All normals then face the scanner.
//
// The thesis' "variable range threshold": an edge between two points is allowed only when
// |r_a - r_b| <= jump_base + jump_factor * min(r_a, r_b), so no triangle bridges a depth jump
// while oblique surfaces, whose neighbouring ranges differ more at larger distances, stay
// connected.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "coop_mapping/rosi/range_image.h"

namespace coop_mapping {
namespace rosi {

struct TriangulationConfig {
  double jump_base = 0.05;    ///< m
  double jump_factor = 0.10;  ///< per metre of range
};

/// Triangles over the points of a range image (indices into RangeImage::points).
struct Mesh {
  std::vector<std::array<uint32_t, 3>> triangles;
};

/// @brief Triangulates the range image from its scan order (6.5.3, Fig. 6.28).
Mesh triangulate(const RangeImage& image, const TriangulationConfig& config);

/// @brief Unnormalized normal of triangle t ((b - a) x (c - a)).
Eigen::Vector3f triangleNormal(const RangeImage& image, const std::array<uint32_t, 3>& t);

/// @brief Vertex positions and colours (r, g, b in [0, 1]) of a TRIANGLE_LIST marker.
void triangleListData(const RangeImage& image, const Mesh& mesh,
                      std::vector<Eigen::Vector3f>* vertices,
                      std::vector<Eigen::Vector3f>* colours);

/// @brief Writes the mesh (the vertices it uses, with their colour) as binary PLY.
bool writePly(const std::string& path, const RangeImage& image, const Mesh& mesh,
              std::string* error);

}  // namespace rosi
}  // namespace coop_mapping
