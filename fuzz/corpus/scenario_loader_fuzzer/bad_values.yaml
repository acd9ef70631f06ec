name: bad
seed: -1
frames: .nan
sensor:
  camera: {width_px: 32.5, focal_px: .inf, fps: 0, bayer: yes}
  laser: {power_mw: "1", stripes: [1]}
processing: {scales_m: [], detrend: lsq, running_average_frames: 0}
