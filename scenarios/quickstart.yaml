# The default scenario (`make run`): the robot drives 1 m over fractal ground in the shade
# (no sun, no jitter), measuring with the paper's head (320 x 240, f = 450 px, 1 mW
# 650 nm stripe, 10 fps) and the paper's processing (difference of frames, maximum per
# row, least-squares detrending, 20-frame running average). The report scores the
# measured multiscale roughness against the simulator's ground truth.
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
  extraction: max
  running_average_frames: 20
