// netcatch/render/vision_scenes.h — seeded test sequences for `netcatch vision eval` and
// `netcatch vision dataset`: one observing pursuer's gimbal camera following a target at 5-60 m,
// against the sky (camera looking up) or the ground (looking down), with other pursuers in view.
//
// Sequence i draws everything from the stream "vision.sequence.<i>" of the run seed, so adding
// sequences never changes the earlier ones. Pursuer 0 carries the camera (not drawn); pursuers
// 1..pursuers_in_view are placed in the field of view beside the line of sight (far enough from the
// target that their projected discs do not cover it), the rest behind the camera. The gimbal points
// near the target with a smooth offset (the target wanders off the image centre).
#pragma once

#include <cstdint>
#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/render/camera.h"
#include "netcatch/render/scene.h"
#include "netcatch/render/vision_pipeline.h"

namespace netcatch::render {

struct SceneConfig {
  int sequences = 16;                    // number of sequences
  int frames = 30;                       // frames per sequence
  double dt = 1.0 / 30.0;                // s, frame interval
  double range_min = 5.0;                // m, camera-target range
  double range_max = 60.0;               // m
  double sky_fraction = 0.5;             // fraction of sequences against the sky (the rest: ground)
  double camera_altitude_min = 15.0;     // m
  double camera_altitude_max = 40.0;     // m
  double target_min_altitude = 3.0;      // m
  double target_speed = 3.0;             // m/s, target motion across the line of sight
  double max_offset_fraction = 0.5;      // gimbal error: target offset from centre / half FOV
  int pursuers = 4;                      // pursuers in the scene, the observer (0) included
  int pursuers_in_view = 1;              // of them, placed in the field of view
  double neighbour_position_noise = 0.2; // m, std dev per axis of the positions received over comms
  Vec3d camera_offset_body{0.17, 0.0, -0.10};  // m, dp_cam^B: gimbal camera in the observer's body frame

  template <class V>
  void Visit(V& v) {
    // Upper bounds (issue 13): a frame is rendered and detected (~3-10 ms); fuzz_cli.py's 50000
    // sequences, 100000 frames and 1e6 pursuers ran for hours. Validate() also bounds
    // sequences x frames.
    v("sequences", sequences, Field{"-", "number of seeded sequences"}.AtLeast(1).AtMost(
        10000, "625x the default evaluation's 16"));
    v("frames", frames, Field{"-", "frames per sequence"}.AtLeast(1).AtMost(
        10000, "over 5 minutes of video at 30 frames/s per sequence"));
    v("dt", dt, Field{"s", "frame interval"}.Positive());
    v("range_min", range_min, Field{"m", "smallest camera-target range"}.Positive());
    v("range_max", range_max, Field{"m", "largest camera-target range"}.Positive());
    v("sky_fraction", sky_fraction, Field{"-", "fraction of sequences against the sky"}.Range(0, 1));
    v("camera_altitude_min", camera_altitude_min, Field{"m", "lowest camera altitude"}.Positive());
    v("camera_altitude_max", camera_altitude_max, Field{"m", "highest camera altitude"}.Positive());
    v("target_min_altitude", target_min_altitude, Field{"m", "the target stays above this"}.NonNegative());
    v("target_speed", target_speed, Field{"m/s", "target speed across the line of sight"}.NonNegative());
    v("max_offset_fraction", max_offset_fraction, Field{"-", "gimbal pointing error / half FOV"}.Range(0, 0.95));
    v("pursuers", pursuers, Field{"-", "pursuers in the scene (observer included)"}.AtLeast(1).AtMost(
        64, "16x the paper's formation of 4 drones in one camera's scene"));
    v("pursuers_in_view", pursuers_in_view, Field{"-", "pursuers placed in the field of view"}.AtLeast(0));
    v("neighbour_position_noise", neighbour_position_noise,
      Field{"m", "std dev of neighbour positions received over comms"}.NonNegative());
    v("camera_offset_body", camera_offset_body, Field{"m", "gimbal camera position in the observer's body frame"});
  }
  void Validate(const std::string& prefix) const;
};

/// One frame of a sequence: the scene, the observer's camera and what it hears of its neighbours.
struct SceneSample {
  int sequence = 0, frame = 0;
  bool sky = true;                             // target against the sky (else the ground)
  double t = 0;                                // s
  SceneSnapshot scene;                         // observer = 0
  CameraPose cam;
  std::vector<Eigen::Vector3d> neighbours_W;   // positions of pursuers 1.. with comms noise
};

/// How `netcatch vision eval` scores the pipeline.
struct EvalConfig {
  int example_frames = 6;   // frames saved as PNG with their boxes drawn
  double match_iou = 0.3;   // a detection matches a truth box at this IoU, or when its centre lies inside it

  template <class V>
  void Visit(V& v) {
    v("example_frames", example_frames, Field{"-", "frames saved as PNG with boxes drawn"}.AtLeast(0));
    v("match_iou", match_iou, Field{"-", "IoU at which a detection matches a truth box"}.Range(0, 1));
  }
};

/// The whole config of `netcatch vision eval` and `netcatch vision dataset`
/// (data/scenarios/vision_default.yaml): the vision sensor's sections at the top level, then the
/// scene sequences and the scoring.
struct VisionRunConfig {
  std::uint64_t seed = 1;
  VisionConfig vision;
  SceneConfig scenes;
  EvalConfig eval;

  template <class V>
  void Visit(V& v) {
    v("seed", seed, Field{"-", "run seed (every random draw comes from a stream named after it)"});
    vision.Visit(v);
    v.Section("scenes", scenes);
    v.Section("eval", eval);
  }
  void Validate() const {
    vision.Validate("");
    scenes.Validate("scenes");
  }
};

/// The frames of sequence `index` (deterministic in seed and index).
std::vector<SceneSample> GenerateSequence(const SceneConfig& cfg, const Intrinsics& K, int index, std::uint64_t seed);

}  // namespace netcatch::render
