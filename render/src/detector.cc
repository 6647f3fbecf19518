// The classical detector and the global-local search (detector.h tells the method).
#include "netcatch/render/detector.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace netcatch::render {

void DetectorConfig::Validate(const std::string& prefix) const {
  if (low_threshold > threshold)
    throw ConfigError(JoinKey(prefix, "low_threshold"), FormatValue(low_threshold),
                      "must be <= " + JoinKey(prefix, "threshold") + " (" + FormatValue(threshold) + ")");
  if (background_median % 2 == 0)
    throw ConfigError(JoinKey(prefix, "background_median"), FormatValue(background_median), "an odd number");
}

cv::Mat AsMat(const Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC3, const_cast<unsigned char*>(image.rgb.data()));
}

// A blob found on a coarse level has a box quantised to 2^level pixels: redo its contrast at full
// resolution against the same (enlarged) background and take the box of the blob's pixels there
// (contrast above `low`: the configured low threshold, or a quarter of the blob's peak if higher,
// so a soft background edge next to a strong object does not join it).
std::optional<PixelBox> ClassicalDetector::Refine(const cv::Mat& base, int level, cv::Rect blob, cv::Point offset,
                                                  double low) const {
  const int s = 1 << level;
  // The blob's box grown by a quarter of its size and a level pixel (thin parts of the object,
  // diluted on the coarse level, may reach beyond it), at full resolution.
  const int gx = 1 + blob.width / 4, gy = 1 + blob.height / 4;
  cv::Rect rl(blob.x - gx, blob.y - gy, blob.width + 2 * gx, blob.height + 2 * gy);
  rl &= cv::Rect(0, 0, bg_.cols, bg_.rows);
  cv::Rect r(rl.x * s, rl.y * s, rl.width * s, rl.height * s);
  r &= cv::Rect(0, 0, base.cols, base.rows);
  if (r.area() <= 0) return std::nullopt;
  cv::resize(bg_(rl), refine_bg_, r.size(), 0, 0, cv::INTER_LINEAR);
  cv::absdiff(base(r), refine_bg_, refine_diff_);
  cv::transform(refine_diff_, refine_contrast_, cv::Matx13f(0.5f, 0.5f, 0.5f));
  cv::threshold(refine_contrast_, refine_mask_, low, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(refine_mask_, refine_labels_, refine_stats_, refine_centroids_, 8, CV_32S);
  int largest = 0;
  for (int k = 1; k < n; ++k) largest = std::max(largest, refine_stats_.at<int>(k, cv::CC_STAT_AREA));
  if (largest == 0) return std::nullopt;
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
  for (int k = 1; k < n; ++k) {
    if (refine_stats_.at<int>(k, cv::CC_STAT_AREA) < std::max(cfg_.min_area, largest / 50)) continue;
    const int x = refine_stats_.at<int>(k, cv::CC_STAT_LEFT), y = refine_stats_.at<int>(k, cv::CC_STAT_TOP);
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x + refine_stats_.at<int>(k, cv::CC_STAT_WIDTH) - 1);
    y1 = std::max(y1, y + refine_stats_.at<int>(k, cv::CC_STAT_HEIGHT) - 1);
  }
  return PixelBox{offset.x + r.x + x0 - 0.5, offset.y + r.y + y0 - 0.5, offset.x + r.x + x1 + 0.5, offset.y + r.y + y1 + 0.5};
}

void ClassicalDetector::DetectLevel(const cv::Mat& base, const cv::Mat& img, int level, int levels_run, double scale,
                                    cv::Point offset, std::vector<Detection>& out) const {
  const int bs = cfg_.background_scale;
  const int sw = std::max(1, img.cols / bs), sh = std::max(1, img.rows / bs);
  if (sw < cfg_.background_median || sh < cfg_.background_median) return;  // too small for a background
  // 1. background: area-average shrink, median, bilinear enlarge.
  cv::resize(img, small_, cv::Size(sw, sh), 0, 0, cv::INTER_AREA);
  cv::medianBlur(small_, median_, cfg_.background_median);
  cv::resize(median_, bg_, img.size(), 0, 0, cv::INTER_LINEAR);
  // 2. colour contrast.
  cv::absdiff(img, bg_, diff_);
  cv::transform(diff_, contrast_, cv::Matx13f(0.5f, 0.5f, 0.5f));
  gray_ready_ = false;
  Blobs(base, img, level, levels_run, scale, offset, cv::Rect(0, 0, img.cols, img.rows), cfg_.low_threshold, 0, out);
}

// 3.-4. Components of contrast > low inside `region` (level pixels) that reach the seed threshold,
// through the shape filters. A blob that fails only for its size or shape but has a strong peak is
// usually an object merged with a background edge (a cloud rim at a coarse level): it is split once
// by re-thresholding its box at 40% of its peak (adaptive hysteresis).
void ClassicalDetector::Blobs(const cv::Mat& base, const cv::Mat& img, int level, int levels_run, double scale,
                              cv::Point offset, cv::Rect region, double low, int depth, std::vector<Detection>& out) const {
  cv::Mat mask, labels, stats, centroids;
  cv::threshold(contrast_(region), mask, low, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  if (n <= 1) return;
  // Per blob: peak contrast and the number of its pixels above the seed threshold (its core).
  std::vector<int> peak(n, 0), core(n, 0);
  const int high = static_cast<int>(std::ceil(std::max(cfg_.threshold, low)));
  for (int y = 0; y < labels.rows; ++y) {
    const int* lab = labels.ptr<int>(y);
    const unsigned char* d = contrast_.ptr<unsigned char>(region.y + y) + region.x;
    for (int x = 0; x < labels.cols; ++x)
      if (lab[x]) {
        if (d[x] > peak[lab[x]]) peak[lab[x]] = d[x];
        if (d[x] >= high) ++core[lab[x]];
      }
  }
  const int bs = cfg_.background_scale;
  const double max_side = cfg_.max_size_fraction * std::min(img.cols, img.rows);
  for (int k = 1; k < n; ++k) {
    if (peak[k] < cfg_.threshold) continue;
    const int lx = stats.at<int>(k, cv::CC_STAT_LEFT), ly = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    const int x = region.x + lx, y = region.y + ly;
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < cfg_.min_area) continue;
    // 4. shape filters. Size and shape failures may be merged blobs: split them (once).
    const bool bad_shape = std::max(w, h) > cfg_.max_aspect * std::min(w, h) || area < cfg_.min_fill * w * h ||
                           std::max(w, h) > max_side;
    // A level models objects up to about half its median window; larger blobs belong to a coarser
    // level (their own darkness leaks into this level's background and inflates them).
    const bool too_big_here = level + 1 < levels_run && std::max(w, h) > 0.6 * bs * cfg_.background_median;
    if (bad_shape || too_big_here) {
      if (depth == 0 && peak[k] * 0.4 > low)
        Blobs(base, img, level, levels_run, scale, offset, cv::Rect(x, y, w, h), 0.4 * peak[k], 1, out);
      continue;
    }
    // A solid object has sharp edges: most of its pixels are well above the seed threshold. A soft
    // background feature (a gap between clouds) ramps slowly through the hysteresis band.
    if (core[k] < cfg_.min_core * area) continue;
    // A coarse level only reports what the finer level cannot hold (large blobs).
    if (level > 0 && std::max(w, h) < 4) continue;
    if (!gray_ready_) {
      cv::cvtColor(img, gray_, cv::COLOR_RGB2GRAY);
      cv::cvtColor(bg_, gray_bg_, cv::COLOR_RGB2GRAY);
      gray_ready_ = true;
    }
    double sum_i = 0, sum_b = 0, sum_blue = 0, sum_bg_blue = 0;
    int cnt = 0;
    for (int yy = ly; yy < ly + h; ++yy) {
      const int* lab = labels.ptr<int>(yy);
      const cv::Vec3b* px = img.ptr<cv::Vec3b>(region.y + yy) + region.x;
      const cv::Vec3b* pb = bg_.ptr<cv::Vec3b>(region.y + yy) + region.x;
      const unsigned char* gi = gray_.ptr<unsigned char>(region.y + yy) + region.x;
      const unsigned char* gb = gray_bg_.ptr<unsigned char>(region.y + yy) + region.x;
      for (int xx = lx; xx < lx + w; ++xx)
        if (lab[xx] == k) {
          sum_i += gi[xx];
          sum_b += gb[xx];
          sum_blue += px[xx][2] - px[xx][0];
          sum_bg_blue += pb[xx][2] - pb[xx][0];
          ++cnt;
        }
    }
    const double mean_i = sum_i / cnt, mean_b = sum_b / cnt;
    if (mean_i > mean_b && mean_i > cfg_.bright_reject) continue;  // the sun, a cloud
    // Bluer than a sky-coloured background (B - R > 15): a patch of clear sky between clouds (a
    // grey drone against the sky is less blue than its background; over the green and brown ground
    // it is bluer, so the test applies to sky backgrounds only).
    if (sum_bg_blue / cnt > 15 && (sum_blue - sum_bg_blue) / cnt > cfg_.max_blueness) continue;
    // Pixel i of this level covers full-resolution pixels [i s, (i + 1) s - 1]: continuous box.
    Detection d;
    d.box = {offset.x + x * scale - 0.5, offset.y + y * scale - 0.5, offset.x + (x + w) * scale - 0.5,
             offset.y + (y + h) * scale - 0.5};
    if (level > 0)
      if (const auto refined = Refine(base, level, cv::Rect(x, y, w, h), offset, std::max(cfg_.low_threshold, 0.25 * peak[k])))
        d.box = *refined;
    d.score = std::min(1.0, peak[k] / 128.0);
    d.level = level;
    out.push_back(d);
  }
}

std::vector<Detection> ClassicalDetector::Detect(const cv::Mat& rgb, cv::Rect roi) const {
  if (roi.area() <= 0) roi = cv::Rect(0, 0, rgb.cols, rgb.rows);
  roi &= cv::Rect(0, 0, rgb.cols, rgb.rows);
  std::vector<Detection> all;
  // Levels that have room for a background (the last one takes every size).
  int levels_run = 0;
  for (int w = roi.width, h = roi.height; levels_run < cfg_.levels; w /= 2, h /= 2, ++levels_run)
    if (w / cfg_.background_scale < cfg_.background_median || h / cfg_.background_scale < cfg_.background_median) break;
  cv::Mat level_img = rgb(roi);
  cv::Mat next;
  double scale = 1;
  for (int level = 0; level < levels_run; ++level) {
    if (level > 0) {
      cv::resize(level_img, next, cv::Size(level_img.cols / 2, level_img.rows / 2), 0, 0, cv::INTER_AREA);
      level_img = next.clone();
      scale *= 2;
    }
    DetectLevel(rgb(roi), level_img, level, levels_run, scale, roi.tl(), all);
  }
  // Fragments: keep the larger boxes; drop a box lying mostly inside one already kept.
  std::sort(all.begin(), all.end(), [](const Detection& a, const Detection& b) {
    if (a.box.area() != b.box.area()) return a.box.area() > b.box.area();
    return a.score > b.score;
  });
  // Boxes inside a larger box found on a coarser level: several of them are fragments of the
  // object the coarse box holds whole (keep the coarse box); a single one from a finer level that
  // fills much of the coarse box is the better measurement of the same object (the coarse
  // background lets some of the object's darkness leak around it: keep the finer box).
  struct Kept {
    Detection coarse, best;
    int inside = 0;
  };
  std::vector<Kept> groups;
  for (const Detection& d : all) {
    Kept* host = nullptr;
    for (Kept& k : groups)
      if (IntersectionArea(d.box, k.coarse.box) > 0.5 * d.box.area()) { host = &k; break; }
    if (!host) {
      groups.push_back({d, d, 0});
      continue;
    }
    ++host->inside;
    const bool better = d.level < host->coarse.level && d.box.area() >= 0.35 * host->coarse.box.area();
    host->best = (host->inside == 1 && better) ? d : host->coarse;
  }
  std::vector<Detection> kept;
  for (const Kept& k : groups) kept.push_back(k.best);
  std::stable_sort(kept.begin(), kept.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  return kept;
}

cv::Rect GlobalLocalTracker::NextRoi(int width, int height) const {
  if (!has_track_) return cv::Rect(0, 0, width, height);
  const int side = std::max(cfg_.local_window, static_cast<int>(std::ceil(2 * size_)));
  const int w = std::min(side, width), h = std::min(side, height);
  const int x = std::clamp(static_cast<int>(std::lround(cx_ - 0.5 * w)), 0, width - w);
  const int y = std::clamp(static_cast<int>(std::lround(cy_ - 0.5 * h)), 0, height - h);
  return cv::Rect(x, y, w, h);
}

std::optional<Detection> GlobalLocalTracker::Update(const std::vector<Detection>& candidates) {
  if (candidates.empty()) {
    if (has_track_ && ++misses_ > cfg_.max_misses) Reset();
    return std::nullopt;
  }
  const Detection* best = &candidates.front();
  if (has_track_) {
    double best_d = INFINITY;
    for (const Detection& d : candidates) {
      const double dist = std::hypot(d.box.cx() - cx_, d.box.cy() - cy_);
      if (dist < best_d) { best_d = dist; best = &d; }
    }
  } else {
    for (const Detection& d : candidates)
      if (d.score > best->score) best = &d;
  }
  has_track_ = true;
  misses_ = 0;
  cx_ = best->box.cx();
  cy_ = best->box.cy();
  size_ = std::max(best->box.width(), best->box.height());
  return *best;
}

std::optional<Detection> GlobalLocalDetector::Step(const cv::Mat& rgb, std::vector<Detection>* candidates) {
  const std::vector<Detection> found = detector_.Detect(rgb, tracker_.NextRoi(rgb.cols, rgb.rows));
  if (candidates) *candidates = found;
  return tracker_.Update(found);
}

}  // namespace netcatch::render
