// netcatch/render/detector.h — the classical MAV detector and the paper's global-local search
// (section IV-A: a full-frame search until the target is found, then a 320x320 window around the
// last detection, back to the full frame after a number of misses).
//
// The paper runs YOLOv5s; netcatch ships no weights, so the detector is classical and documented:
//   1. background: the image shrunk by `background_scale` (area average), median-filtered
//      (`background_median` cells, so objects smaller than about half the median window vanish),
//      and enlarged back (bilinear);
//   2. contrast D = (|R - R_bg| + |G - G_bg| + |B - B_bg|) / 2 per pixel (colour, so a grey drone on
//      green fields stands out as well as a dark one on the sky);
//   3. hysteresis: connected components of D > low_threshold that reach D > threshold; a blob
//      that fails the size/shape filters with a strong peak is split once by re-thresholding it at
//      40% of its peak (an object merged with a cloud rim);
//   4. shape filters: area, aspect ratio, fill of the box, core (the fraction of the blob above the
//      seed threshold: solid objects have sharp edges, cloud gaps do not), size; blobs
//      brighter than their background and brighter than `bright_reject` (the sun, clouds) are
//      rejected, and so are blobs bluer than their background (B - R above the background's by
//      max_blueness: clear sky between clouds): a drone is
//      a dark or mid-grey object, and seen from below it is darker than the sky;
//   5. all of it on an image pyramid (levels 0..levels-1, each half the previous) so large, close
//      targets are found on a coarse level (and their box re-measured at full resolution); a box
//      lying mostly inside a larger kept box is dropped (fragments).
// The detector is class-agnostic (the target and the pursuers look alike): neighbour elimination
// (neighbours.h) removes the pursuers afterwards.
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "netcatch/core/config.h"
#include "netcatch/render/scene.h"

namespace netcatch::render {

struct DetectorConfig {
  double threshold = 30;         // contrast units (see header), seed of a blob
  double low_threshold = 15;     // contrast units, extent of a blob (hysteresis)
  int background_scale = 8;      // px per background cell
  int background_median = 5;     // cells, median window of the background (odd)
  int levels = 4;                // pyramid levels (1 = full resolution only)
  int min_area = 3;              // px (at the level where the blob is found)
  double max_aspect = 5.0;       // longer / shorter side of the box
  double min_fill = 0.12;        // blob pixels / box pixels
  double min_core = 0.3;         // blob pixels above threshold / blob pixels (sharp edges)
  double max_size_fraction = 0.6;  // box side / window side, larger blobs are background
  double bright_reject = 185;    // grey level: brighter-than-background blobs above it are rejected
  double max_blueness = 12;      // blob B - R minus its background's B - R above which it is clear sky
  int local_window = 320;        // px, side of the local search window (paper: 320x320)
  int max_misses = 3;            // consecutive misses in local mode before going global

  template <class V>
  void Visit(V& v) {
    v("threshold", threshold, Field{"-", "contrast that seeds a blob ((|dR|+|dG|+|dB|)/2, 0-382)"}.Positive());
    v("low_threshold", low_threshold, Field{"-", "contrast that extends a blob (hysteresis)"}.Positive());
    v("background_scale", background_scale, Field{"px", "background cell size"}.AtLeast(2));
    v("background_median", background_median, Field{"cells", "median window of the background (odd)"}.AtLeast(3));
    v("levels", levels, Field{"-", "pyramid levels searched (1 = full resolution only)"}.AtLeast(1));
    v("min_area", min_area, Field{"px", "smallest blob area"}.AtLeast(1));
    v("max_aspect", max_aspect, Field{"-", "largest box aspect ratio"}.AtLeast(1));
    v("min_fill", min_fill, Field{"-", "smallest blob area / box area"}.Range(0, 1));
    v("min_core", min_core, Field{"-", "smallest fraction of a blob above the seed threshold"}.Range(0, 1));
    v("max_size_fraction", max_size_fraction, Field{"-", "largest box side / window side"}.Range(0.01, 1));
    v("bright_reject", bright_reject, Field{"grey", "bright blobs above this are the sun or cloud rims"}.Range(0, 256));
    v("max_blueness", max_blueness,
      Field{"grey", "blobs whose B - R exceeds their background's by this are clear sky"}.Range(-256, 256));
    v("local_window", local_window, Field{"px", "side of the local search window"}.AtLeast(32));
    v("max_misses", max_misses, Field{"-", "misses in local mode before the global search resumes"}.AtLeast(0));
  }
  /// low_threshold <= threshold, odd median; throws ConfigError naming prefix.key.
  void Validate(const std::string& prefix) const;
};

/// One detection: a box in full-image pixel coordinates and a score in (0, 1].
struct Detection {
  PixelBox box;
  double score = 0;  // peak contrast / 128, capped at 1
  int level = 0;     // pyramid level where it was found
};

/// An RGB8 image as a cv::Mat header over the same bytes (no copy).
cv::Mat AsMat(const Image& image);

class ClassicalDetector {
 public:
  explicit ClassicalDetector(const DetectorConfig& cfg) : cfg_(cfg) {}
  /// Detections inside `roi` (full-image pixels; an empty rect = the whole image), boxes in
  /// full-image coordinates, best score first. `rgb` is CV_8UC3.
  std::vector<Detection> Detect(const cv::Mat& rgb, cv::Rect roi = {}) const;
  const DetectorConfig& config() const { return cfg_; }

 private:
  void DetectLevel(const cv::Mat& base, const cv::Mat& img, int level, int levels_run, double scale, cv::Point offset,
                   std::vector<Detection>& out) const;
  void Blobs(const cv::Mat& base, const cv::Mat& img, int level, int levels_run, double scale, cv::Point offset,
             cv::Rect region, double low, int depth, std::vector<Detection>& out) const;
  std::optional<PixelBox> Refine(const cv::Mat& base, int level, cv::Rect blob, cv::Point offset, double low) const;
  DetectorConfig cfg_;
  // Scratch images reused between calls (the detector is not thread-safe).
  mutable cv::Mat small_, median_, bg_, diff_, contrast_, gray_, gray_bg_;
  mutable bool gray_ready_ = false;
  mutable cv::Mat refine_bg_, refine_diff_, refine_contrast_, refine_mask_, refine_labels_, refine_stats_, refine_centroids_;
};

/// The global-local search state of one camera.
class GlobalLocalTracker {
 public:
  explicit GlobalLocalTracker(const DetectorConfig& cfg) : cfg_(cfg) {}
  /// Where to search next in an image of this size: the whole image (global) or the local window
  /// (max(local_window, 2 x the last box) wide, centred on the last detection, kept inside the image).
  cv::Rect NextRoi(int width, int height) const;
  bool local() const { return has_track_; }
  /// Picks the target among the candidates found in NextRoi (after neighbour elimination): in local
  /// mode the one nearest the last detection, in global mode the best score. No candidate counts a
  /// miss; more than max_misses consecutive misses return to the global search.
  std::optional<Detection> Update(const std::vector<Detection>& candidates);
  void Reset() { has_track_ = false; misses_ = 0; }

 private:
  DetectorConfig cfg_;
  bool has_track_ = false;
  int misses_ = 0;
  double cx_ = 0, cy_ = 0, size_ = 0;
};

/// The detector and the tracker together: one call per frame.
class GlobalLocalDetector {
 public:
  explicit GlobalLocalDetector(const DetectorConfig& cfg) : detector_(cfg), tracker_(cfg) {}
  /// Searches the frame (global or local window) and returns the chosen detection, if any;
  /// `candidates` (optional) receives every detection found in the searched region.
  std::optional<Detection> Step(const cv::Mat& rgb, std::vector<Detection>* candidates = nullptr);
  ClassicalDetector& detector() { return detector_; }
  GlobalLocalTracker& tracker() { return tracker_; }

 private:
  ClassicalDetector detector_;
  GlobalLocalTracker tracker_;
};

}  // namespace netcatch::render
