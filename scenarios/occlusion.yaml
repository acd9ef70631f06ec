# Gravel measured against the ground under the whole stripe (issue 21; docs/roughness.md,
# "Occlusion bias"). With the quickstart head (plane 0.27 m ahead, seen 45 degrees down) and
# processing (rows of confidence < 0.6 dropped), the estimate on gravel is within 1-2 % of
# the truth at the measured positions (roughness.paired_relative_error) but about 20 % below
# the ground truth (roughness.relative_error): the rows it loses are the dim, foreshortened
# flanks of stones, the roughest part of the profile. This file keeps more of them:
#   - the laser plane 0.17 m ahead (sensor.laser.ahead_m), viewed 58 degrees down, so the
#     camera sees the flanks less obliquely (and relief hides none of the stripe);
#   - rows down to confidence 0.4 kept, with the Hampel despiker replacing the isolated
#     wrong rows that a lower threshold lets in.
# Tuned on the development seeds 11-13 (40 frames); the held-out check on seeds 21-23 is in
# docs/roughness.md. The cost: the stripe covers 0.15 m across instead of 0.20 m, so the
# 180 mm scale has no window with 80 % of its samples and reports null.
name: occlusion
seed: 21
frames: 100
backend: sim

terrain:
  base: {type: gravel}
  size_m: [2.0, 1.0]
  resolution_m: 0.001

sensor:
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10}
  laser: {power_mw: 1.0, wavelength_nm: 650, stripes: 1, ahead_m: 0.17}

lighting:
  sun: {irradiance_w_m2: 0}

platform:
  speed_m_s: 0.1
  follow_terrain: false
  jitter: {vertical_std_m: 0, roll_std_deg: 0}

processing:
  scales_m: [0.010, 0.020, 0.030, 0.050, 0.075, 0.100, 0.140, 0.180]
  detrend: ls
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: true
  weak_row_confidence: 0.4
  despike: hampel
  running_average_frames: 20
