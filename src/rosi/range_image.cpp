// RoSi geometry (thesis 6.5.1); see range_image.h for the frame and the rotation term.
#include "coop_mapping/rosi/range_image.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace coop_mapping {
namespace rosi {

size_t RangeImage::validCount() const {
  return static_cast<size_t>(std::count(valid.begin(), valid.end(), uint8_t{1}));
}

double rotationAngleAt(const LineData& line, int i) {
  const int n = static_cast<int>(line.ranges.size());
  if (n < 2) return line.rotation_angle;
  // 6.5.1: beta_i = beta_end - (n-1-i)/(n-1) * RG * t_s, beta_end = beta_start + RG * t_s.
  const double frac = static_cast<double>(i) / static_cast<double>(n - 1);
  return line.rotation_angle + frac * line.rotation_speed * line.line_duration;
}

Eigen::Vector3d rosiDirection(double alpha, double beta) {
  const double sa = std::sin(alpha);
  return Eigen::Vector3d(std::cos(alpha), sa * std::cos(beta), sa * std::sin(beta));
}

Eigen::Vector3d rosiPoint(double alpha, double beta, double range) {
  return range * rosiDirection(alpha, beta);
}

bool validateLine(const LineData& line, const GeometryConfig& config, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) {
      std::ostringstream s;
      s << "RoSi line " << line.line_index << " of scan " << line.scan_id << ": " << why;
      *error = s.str();
    }
    return false;
  };
  if (config.points_per_line > 0 &&
      static_cast<int>(line.ranges.size()) != config.points_per_line) {
    return fail("has " + std::to_string(line.ranges.size()) + " ranges, expected " +
                std::to_string(config.points_per_line));
  }
  if (line.ranges.size() < 2) return fail("has fewer than 2 ranges");
  if (!line.intensities.empty() && line.intensities.size() != line.ranges.size()) {
    return fail("has " + std::to_string(line.intensities.size()) + " intensities for " +
                std::to_string(line.ranges.size()) + " ranges");
  }
  if (!std::isfinite(line.rotation_angle)) return fail("rotation angle missing (not finite)");
  if (!std::isfinite(line.rotation_speed) ||
      std::abs(line.rotation_speed) > config.max_abs_rotation_speed) {
    return fail("rotation speed missing or implausible");
  }
  if (!std::isfinite(line.line_duration) || line.line_duration < 0.0 ||
      line.line_duration > config.max_line_duration) {
    return fail("line duration missing or implausible");
  }
  if (!std::isfinite(line.angle_min) || !std::isfinite(line.angle_increment) ||
      line.angle_increment == 0.0f) {
    return fail("scan angles missing (angle_min/angle_increment)");
  }
  const double span = std::abs(line.angle_increment) * (line.ranges.size() - 1);
  if (span > 2.0 * M_PI + 1e-6) return fail("scan angles span more than a full turn");
  return true;
}

namespace {
// The lines in line_index order, all valid, of one scan with equal lengths and angles, no
// index twice; false with *error naming the first problem.
bool orderedLines(const std::vector<LineData>& lines, const GeometryConfig& config,
                  std::vector<const LineData*>* order, std::string* error) {
  if (lines.empty()) {
    if (error) *error = "no RoSi lines to assemble";
    return false;
  }
  order->reserve(lines.size());
  for (const auto& l : lines) {
    std::string why;
    if (!validateLine(l, config, &why)) {
      if (error) *error = why;
      return false;
    }
    order->push_back(&l);
  }
  std::stable_sort(order->begin(), order->end(), [](const LineData* a, const LineData* b) {
    return a->line_index < b->line_index;
  });
  const LineData& first = *order->front();
  const int cols = static_cast<int>(first.ranges.size());
  for (const LineData* l : *order) {
    if (static_cast<int>(l->ranges.size()) != cols || l->scan_id != first.scan_id ||
        l->angle_min != first.angle_min || l->angle_increment != first.angle_increment) {
      if (error) {
        *error = "RoSi line " + std::to_string(l->line_index) +
                 " does not match the first line of the scan (length, scan id or angles)";
      }
      return false;
    }
  }
  for (size_t k = 1; k < order->size(); ++k) {
    if ((*order)[k]->line_index == (*order)[k - 1]->line_index) {
      if (error) *error = "duplicate RoSi line index " + std::to_string((*order)[k]->line_index);
      return false;
    }
  }
  return true;
}

// An empty image of rows x cols for the scan of `first`.
void initImage(const LineData& first, int rows, int cols, RangeImage* image) {
  RangeImage& img = *image;
  img = RangeImage();
  img.rows = rows;
  img.cols = cols;
  img.scan_id = first.scan_id;
  img.stamp = first.stamp;
  const size_t n = static_cast<size_t>(img.rows) * cols;
  img.points.assign(n, Eigen::Vector3f::Zero());
  img.ranges.assign(n, 0.0f);
  img.intensities.assign(n, 0.0f);
  img.valid.assign(n, 0);
  img.rgb.assign(n, {128, 128, 128});
  img.coloured.assign(n, 0);
  img.pixel_u.assign(n, -1.0f);
  img.pixel_v.assign(n, -1.0f);
  img.label.assign(n, -1);
  img.row_beta.resize(img.rows);
  img.row_line_index.resize(img.rows);
  img.col_alpha.resize(cols);
}

// Row r of the image from line l; ca / sa: cos / sin of the column angles alpha.
void fillRow(int r, const LineData& l, const GeometryConfig& config, const std::vector<double>& ca,
             const std::vector<double>& sa, RangeImage* image, AssemblyStats* st) {
  RangeImage& img = *image;
  const int cols = img.cols;
  img.row_beta[r] = l.rotation_angle;
  img.row_line_index[r] = l.line_index;
  const double rmax = config.max_range > 0.0
                          ? std::min<double>(config.max_range, l.range_max > 0 ? l.range_max : 1e30)
                          : (l.range_max > 0 ? l.range_max : 1e30);
  const double limit = rmax - config.max_range_margin;
  // In-line rotation: beta_i = beta_start + i/(n-1) * RG * t_s (6.5.1).
  const double dbeta = l.rotation_speed * l.line_duration / static_cast<double>(cols - 1);
  const double c0 = std::cos(l.rotation_angle), s0 = std::sin(l.rotation_angle);
  const double cd = std::cos(dbeta), sd = std::sin(dbeta);
  double cb = c0, sb = s0;  // cos/sin of beta_i by angle addition (exact up to rounding)
  const bool has_int = !l.intensities.empty();
  for (int c = 0; c < cols; ++c) {
    const size_t k = img.index(r, c);
    const float range = l.ranges[c];
    if (std::isfinite(range) && range > config.min_range && range < limit) {
      const double rr = range;
      img.points[k] =
          Eigen::Vector3f(static_cast<float>(rr * ca[c]), static_cast<float>(rr * sa[c] * cb),
                          static_cast<float>(rr * sa[c] * sb));
      img.ranges[k] = range;
      img.valid[k] = 1;
      ++st->valid_points;
    } else {
      ++st->no_return;
    }
    if (has_int && std::isfinite(l.intensities[c])) img.intensities[k] = l.intensities[c];
    const double ncb = cb * cd - sb * sd;
    sb = sb * cd + cb * sd;
    cb = ncb;
  }
}
}  // namespace

bool assembleRangeImage(const std::vector<LineData>& lines, const GeometryConfig& config,
                        RangeImage* image, AssemblyStats* stats, std::string* error) {
  std::vector<const LineData*> order;
  if (!orderedLines(lines, config, &order, error)) return false;
  const LineData& first = *order.front();
  const int cols = static_cast<int>(first.ranges.size());
  RangeImage& img = *image;
  initImage(first, static_cast<int>(order.size()), cols, &img);

  // Per-column trigonometry of alpha is shared by all lines.
  std::vector<double> ca(cols), sa(cols);
  for (int c = 0; c < cols; ++c) {
    const double alpha = first.angle_min + static_cast<double>(c) * first.angle_increment;
    img.col_alpha[c] = static_cast<float>(alpha);
    ca[c] = std::cos(alpha);
    sa[c] = std::sin(alpha);
  }

  AssemblyStats st;
  st.lines = img.rows;
  for (int r = 0; r < img.rows; ++r) fillRow(r, *order[r], config, ca, sa, &img, &st);
  if (img.rows > 1) {
    img.rotation_per_row =
        (img.row_beta.back() - img.row_beta.front()) / static_cast<double>(img.rows - 1);
  } else {
    img.rotation_per_row = first.rotation_speed * first.line_duration;
  }
  if (stats) *stats = st;
  return true;
}

}  // namespace rosi
}  // namespace coop_mapping
