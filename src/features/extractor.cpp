#include "coop_mapping/features/extractor.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coop_mapping/features/classification.h"
#include "coop_mapping/features/detection.h"
#include "coop_mapping/features/meanshift.h"
#include "coop_mapping/features/segmentation.h"

namespace coop_mapping {
namespace features {

bool validatePair(const cv::Mat& left, const cv::Mat& right, const StereoCamera& cam,
                  std::string* error) {
  std::ostringstream why;
  if (left.empty() || right.empty()) {
    why << "empty image (left " << left.cols << "x" << left.rows << ", right " << right.cols << "x"
        << right.rows << ")";
  } else if (left.type() != CV_8UC3 || right.type() != CV_8UC3) {
    why << "images must be 8-bit 3-channel (bgr8)";
  } else if (left.size() != right.size()) {
    why << "left " << left.cols << "x" << left.rows << " and right " << right.cols << "x"
        << right.rows << " differ in size";
  } else if (left.cols != cam.width || left.rows != cam.height) {
    why << "image " << left.cols << "x" << left.rows << " does not match camera_info " << cam.width
        << "x" << cam.height;
  } else if (left.cols < 16 || left.rows < 16) {
    why << "image too small";
  }
  if (why.str().empty()) return true;
  if (error) *error = why.str();
  return false;
}

StereoFeatureExtractor::StereoFeatureExtractor(FeatureConfig cfg) : cfg_(std::move(cfg)) {}

ExtractionResult StereoFeatureExtractor::process(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                                 const StereoCamera& cam,
                                                 std::string* error) const {
  ExtractionResult res;
  if (!validatePair(left_bgr, right_bgr, cam, error)) return res;
  if (cfg_.classes.empty()) {
    if (error) *error = "no feature classes configured";
    return res;
  }
  // Stage-1 images of this thread, reused from frame to frame (a fresh 640x480 image costs
  // ~1 ms of page faults here, more than computing it).
  thread_local Preprocessed tl_pre[2];
  Preprocessed* pre = tl_pre;  // the caller's buffers, also when a worker thread runs a task
  const cv::Mat* input[2] = {&left_bgr, &right_bgr};
  std::vector<Hypothesis>* hyps[2] = {&res.left_hypotheses, &res.right_hypotheses};
  const bool mean_shift = cfg_.segmentation == Segmentation::kMeanShift;
  // Stages 1-3 of the two images are independent: one task per image (two cores in
  // parallel; serial when OpenCV is limited to one thread, as in the benchmark).
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& range) {
    for (int k = range.start; k < range.end; ++k) {
      // Region growing needs HSV and O1 only where a class colour can be (sparse stage 1,
      // the same regions); mean shift filters the whole image.
      if (mean_shift) {
        preprocess(*input[k], &pre[k]);
      } else {
        preprocessSparse(*input[k], cfg_.classes, &pre[k]);
      }
      const std::vector<Region> regions =
          mean_shift ? segmentRegionsMeanShift(pre[k], cfg_) : segmentRegions(pre[k], cfg_);
      // Stage 3 (edges of the original images in both variants).
      *hyps[k] = detectFeatures(pre[k], regions, cfg_);
    }
  });
  const Preprocessed& pl = pre[0];
  const Preprocessed& pr = pre[1];
  // Stage 4.
  const std::vector<Correspondence> matches =
      matchHypotheses(res.left_hypotheses, res.right_hypotheses, cam, cfg_);
  std::vector<bool> matched(res.left_hypotheses.size(), false);
  for (const Correspondence& m : matches) {
    matched[m.left] = true;
    StereoFeature f;
    const Rejection why =
        classifyPair(res.left_hypotheses[m.left], res.right_hypotheses[m.right], cam, cfg_, &f);
    if (why != Rejection::NONE) {
      res.rejected.push_back(
          {f.class_index, res.left_hypotheses[m.left].region.bbox, why, f.width, f.height});
      continue;
    }
    if (cfg_.detect_corners && f.cls == FeatureClass::DOOR)
      f.corners = doorCorners(f, pl, pr, cam, cfg_);
    res.features.push_back(std::move(f));
  }
  for (size_t i = 0; i < matched.size(); ++i)
    if (!matched[i])
      res.rejected.push_back({res.left_hypotheses[i].region.class_index,
                              res.left_hypotheses[i].region.bbox, Rejection::NO_CORRESPONDENCE, 0,
                              0});
  pre[0].bgr.release();  // do not keep the caller's images alive
  pre[1].bgr.release();
  return res;
}

void drawResult(cv::Mat* img, const ExtractionResult& result) {
  for (const RejectedFeature& r : result.rejected)
    cv::rectangle(*img, r.bbox, cv::Scalar(128, 128, 128), 1);
  for (const StereoFeature& f : result.features) {
    // Fig. 6.19: frame lines red for doors, yellow for extinguishers; yellow centre point.
    const cv::Scalar colour =
        f.cls == FeatureClass::DOOR ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 255, 255);
    const Hypothesis& h = f.left;
    const cv::Point p00(cvRound(h.x0()), cvRound(h.topAt(h.x0()))),
        p10(cvRound(h.x1()), cvRound(h.topAt(h.x1())));
    const cv::Point p01(cvRound(h.x0()), cvRound(h.bottomAt(h.x0()))),
        p11(cvRound(h.x1()), cvRound(h.bottomAt(h.x1())));
    cv::line(*img, p00, p10, colour, 2);
    cv::line(*img, p00, p01, colour, 2);
    cv::line(*img, p10, p11, colour, 2);
    if (f.cls != FeatureClass::DOOR) cv::line(*img, p01, p11, colour, 2);
    const cv::Point c(cvRound(0.5 * (h.x0() + h.x1())), cvRound(0.5 * (h.y0() + h.y1())));
    cv::circle(*img, c, 4, cv::Scalar(0, 255, 255), cv::FILLED);
    for (const Corner& k : f.corners)
      cv::rectangle(*img, cv::Rect(cvRound(k.left.x) - 4, cvRound(k.left.y) - 4, 9, 9),
                    cv::Scalar(255, 0, 0), 2);
  }
}

}  // namespace features
}  // namespace coop_mapping
