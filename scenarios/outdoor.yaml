# Outdoors by default (issue 24): the quickstart head on dirt in 600 W/m^2 of sun, behind
# a 10 nm band-pass filter at the laser line, with a 50 mW stripe (the laser-power study,
# docs/studies.md: about 26 mW is the least for 95 % of rows in full sun behind the filter;
# 50 mW leaves margin for 1000 W/m^2), driving at 0.2 m/s with the wheels following the
# terrain and 1 mm / 0.5 degree of head jitter. No exposure key is set: the head's exposure
# loop is to hold the stripe's peak below saturation and dim the laser when the background
# would get too dark for the motion match (docs/design.md §6, the exposure loop). Scored
# like quickstart against the simulator's truth.
# Measured at 4d9e420 (100 frames, docs/studies.md "Outdoors: the measurement in sun"):
# rows found 99.2 / 99.8 / 99.9 % on development seeds 1 / 12 / 13, 99.5 / 99.6 / 99.9 % on
# evaluation seeds 61 / 62 / 63 and 99.6 % on 91 / 92 / 93 (never run on this file before),
# every scale from 20 mm within 2.9 % of the truth, height RMSE 0.15-0.18 mm; the loop dims
# the laser to 18-32 mW. With quickstart's weak-row threshold (0.6) and no occlusion gain
# (f8b1289): 91.8-99.4 % of the rows, within 3 %. Before the measurement's fixes (c0b3e92):
# 86.7-97.4 %, +12 to +35 % at 100 mm (the exposure loop's steps and the head's pitching
# between frames left the ground's texture in the frame difference).
name: outdoor
seed: 1
frames: 100
backend: sim

terrain:
  base:
    type: dirt
  size_m: [3.0, 1.0]
  resolution_m: 0.001

sensor:
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10, bandpass_nm: 10}
  laser: {power_mw: 50.0, wavelength_nm: 650, stripes: 1}

lighting:
  sun: {irradiance_w_m2: 600, elevation_deg: 60}

platform:
  speed_m_s: 0.2
  follow_terrain: true
  jitter: {vertical_std_m: 0.001, roll_std_deg: 0.5}

processing:
  # quickstart.yaml's measuring chain (its comment says why each step), with two changes
  # for the sun.
  scales_m: [0.010, 0.020, 0.030, 0.050, 0.075, 0.100, 0.140, 0.180]
  detrend: ls
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: true
  # Rows kept down to confidence 0.3, not quickstart's 0.6: in sun the residual of the sunlit
  # ground in the frame difference (about 20 DN on gravel at 1000 W/m^2) makes the rows
  # where the stripe is dim (a stone's steep or dark face) read 0.3-0.6 although their
  # centre is on the line; 0.6 was set against occluded rows that won at 0.51-0.54, which
  # the stray-row rule now drops (docs/design.md §6, "Rows the camera cannot see").
  weak_row_confidence: 0.3
  # The correction for the ground the camera cannot see (docs/roughness.md, fitted on
  # stones): on gravel outdoors the hidden valleys read -6 to -7 % without it; on dirt and
  # rough paper fewer than 1 % of the rows are without a height, so it adds under 2 %.
  occlusion_gain: 2.0
  running_average_frames: 20

# The acceptance criteria stated above: the stripe found on at least 95 % of the visible rows
# (the laser-power study's target) and quickstart's 10 % check at every scale from 20 mm
# (measured: 99.2 % of rows and within 1.6 % on seed 1 at this file's commit). `roughscan
# run --check` exits 1 when one fails.
checks:
  - {metric: profile.detected_fraction, op: ge, threshold: 0.95, why: "stripe found on >= 95 % of rows in sun"}
  - {metric: roughness.relative_error.20mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.30mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.50mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.75mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.100mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.140mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.180mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
