// Per-thread scratch images of the feature extractor (private to src/features). On the
// target platform a fresh 0.3-1 MB image costs about as much in page faults as computing
// it, and the region sizes change every frame, so cv::Mat::create would reallocate: instead
// each slot is one growing buffer, and callers get a header of the size they need into it.
// OpenCV functions write into such a header without allocating (create() is a no-op when
// size and type match).
#pragma once

#include <opencv2/core.hpp>

namespace coop_mapping {
namespace features {
namespace detail {

enum ScratchSlot { kMask = 0, kHoles, kHoleLabels, kEdges, kSlots };

/// @brief A rows x cols header of `type` into this thread's buffer `slot`; contents undefined.
inline cv::Mat scratch(int slot, int rows, int cols, int type) {
  thread_local cv::Mat buffers[kSlots];
  cv::Mat& b = buffers[slot];
  if (b.empty() || b.type() != type || b.rows < rows || b.cols < cols)
    b.create(std::max(rows, b.type() == type ? b.rows : 0),
             std::max(cols, b.type() == type ? b.cols : 0), type);
  return b(cv::Rect(0, 0, cols, rows));
}

}  // namespace detail
}  // namespace features
}  // namespace coop_mapping
