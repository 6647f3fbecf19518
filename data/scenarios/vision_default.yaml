# netcatch vision eval / dataset: the default evaluation of the vision pipeline (render/).
# Every key is listed by `netcatch vision eval --set` errors and in render/*.h (schema with units).
seed: 1
camera:                 # the zoom gimbal camera
  width: 1280           # px
  height: 720           # px
  hfov_deg: 30          # deg; fx = fy = 0.5 width / tan(hfov / 2) = 2389 px
  fx: auto
  fy: auto
  cx: auto
  cy: auto
render:
  backend: osmesa       # osmesa | egl
  target_mesh: meshes/target_mavic.obj
  pursuer_mesh: meshes/pursuer_m300.obj
  sun_azimuth_deg: 135
  sun_elevation_deg: 50
  cloud_cover: 0.45
  texture_seed: 7
  background_cell: 16   # px, sky/ground shading grid
detector:
  threshold: 30         # chosen on seeds 1-2 (64 sequences each), checked on seed 3
  low_threshold: 15
  levels: 4
  local_window: 320     # px (paper: 320x320)
  max_misses: 3
neighbours:
  radius: 0.74          # m, pursuer bounding sphere
  margin: 1.5
  overlap_threshold: 0.3
bearing:
  pixel_noise_px: 0.5
scenes:
  sequences: 16
  frames: 30
  dt: 0.0333333
  range_min: 5
  range_max: 60
  sky_fraction: 0.5
  pursuers: 4
  pursuers_in_view: 2
  neighbour_position_noise: 0.2
eval:
  example_frames: 8
  match_iou: 0.3
