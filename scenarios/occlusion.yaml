# Gravel measured against the ground under the whole stripe (issue 21; docs/roughness.md,
# "Occlusion bias"). With the quickstart head (plane 0.27 m ahead, seen 45 degrees down) and
# processing (rows of confidence < 0.6 dropped), the estimate on gravel is within 1-2 % of
# the truth at the measured positions (roughness.paired_relative_error) but about 20 % below
# the ground truth (roughness.relative_error): the rows it loses (about 11 % on gravel) are
# the dim, foreshortened flanks of stones and the valleys behind them, the roughest part of
# the profile. This file keeps the quickstart head and processing and corrects the headline
# sigma for the rows lost: sigma x (1 + occlusion_gain f), f the fraction of the measured
# profiles' rows without a height (core/measure/occlusion_correction.hpp; report.json
# roughness.occlusion_missing_fraction / occlusion_factor).
# occlusion_gain 2.0 is the least-squares fit over gravel and coarse gravel, six heads
# (scenarios/sweeps/occlusion_head.yaml), development seeds 11-13; the held-out check on
# seeds 21-23 against one laser without the correction and against the earlier geometric
# configuration (plane 0.17 m ahead, confidence 0.4 + Hampel) is in docs/roughness.md.
# The gain holds for stones (gravel, coarse gravel) only: on the fBm, dirt or rough paper,
# whose lost rows are not the roughest, leave it at 0 (the default).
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
  laser: {power_mw: 1.0, wavelength_nm: 650, stripes: 1, ahead_m: 0.27}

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
  weak_row_confidence: 0.6
  running_average_frames: 20
  occlusion_gain: 2.0

checks:
  - {metric: roughness.relative_error.20mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the ground truth"}
  - {metric: roughness.relative_error.30mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the ground truth"}
  - {metric: roughness.relative_error.50mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the ground truth"}
  - {metric: roughness.relative_error.75mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the ground truth"}
  - {metric: roughness.relative_error.100mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the ground truth"}
  - {metric: roughness.relative_error.140mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the ground truth"}
  - {metric: roughness.relative_error.180mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the ground truth"}
