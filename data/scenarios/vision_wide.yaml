# netcatch vision eval on a 640x480 wide-angle camera (60 deg): targets from about 3 px (60 m)
# to 40 px (5 m), the small-target end of the detector. Everything else as vision_default.yaml.
includes: [vision_default.yaml]
camera:
  width: 640
  height: 480
  hfov_deg: 60
