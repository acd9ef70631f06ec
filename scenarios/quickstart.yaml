# The default scenario (`make run`): the robot drives 1 m over fractal ground in the shade
# (no sun, no jitter), measuring with the paper's head (320 x 240, f = 450 px, 1 mW
# 650 nm stripe, 10 fps) and the paper's processing chain (motion-compensated difference
# of frames, stripe per row, least-squares detrending, 20-frame running average). The
# report scores the measured multiscale roughness against the simulator's ground truth.
#
# Two steps go beyond the paper here, because with the paper's own choices the textured
# ground swamps the 1 mW stripe: the difference is taken on the red-minus-green plane
# instead of the red channel, and the stripe centre is a Gaussian sub-pixel fit with rows
# of confidence < 0.6 dropped instead of the no-threshold maximum. Measured on this file
# (100 frames, seed 1): within 6.3 % of the true std at 20 mm and within 3.3 % at every
# scale >= 30 mm (uncorrected; the noise-corrected headline: within 1.4 % at >= 20 mm); the paper's red-channel maximum overestimates it 10- to 60-fold (the
# missed rows become random heights). The threshold is 0.6, not 0.5, because at 0.5 a few
# occluded rows per run on gravel win with confidence 0.51-0.54, 30-58 mm off, and lift the
# run average 12-20 % over the truth; at 0.6 dirt, gravel and rough paper all pass the 10 %
# check (docs/roughness.md, "the 10 % check", has the per-surface --set lines and figures).
# Try the paper's settings with:
#   roughscan run scenarios/quickstart.yaml --set processing.stripe_signal=red \
#     --set processing.extraction=max --set processing.reject_weak_rows=false
name: quickstart
seed: 1
frames: 100
backend: sim

terrain:
  base:
    type: fbm
    rms_height_m: 0.005  # RMS height of the fractal field
    hurst: 0.7           # roughness grows as scale^0.7 (PSD ~ f^-3.4)
  size_m: [2.0, 1.0]
  resolution_m: 0.001

sensor:
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10}
  laser: {power_mw: 1.0, wavelength_nm: 650, stripes: 1}

lighting:
  sun: {irradiance_w_m2: 0}

platform:
  speed_m_s: 0.1
  jitter: {vertical_std_m: 0, roll_std_deg: 0}

processing:
  scales_m: [0.010, 0.020, 0.030, 0.050, 0.075, 0.100, 0.140, 0.180]
  detrend: ls
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: true
  weak_row_confidence: 0.6
  running_average_frames: 20

# The acceptance criterion above (docs/roughness.md, "the 10 % check"): the run-averaged std
# within 10 % of the truth at every scale from 20 mm, the scales the measurement above
# covers (at 10 mm this file measures +17 % on seed 1). `roughscan run --check` exits 1
# when one fails.
checks:
  - {metric: roughness.relative_error.20mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.30mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.50mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.75mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.100mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.140mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
  - {metric: roughness.relative_error.180mm, op: abs_le, threshold: 0.10, why: "std within 10 % of the truth"}
