# Paper §4 as one closed loop: a winding dirt path (1 m wide, about 19 m long) across a
# lawn with gravel patches beside it. The robot starts on the path, measures the roughness
# of the ground in front while driving, surveys with the laser off (tilt 0..45 degrees in
# 15-degree steps), builds a mosaic, smooths it (SNN), segments it (CSC), labels the
# regions from the measured roughness and its colour memory, maps them on the ground
# (flat earth) and steers to a smooth patch 1.5 m ahead. Scored against the simulator's
# class map: distance followed, on-path fraction, cross-track error, traversable-label
# pixel accuracy (CSC and the OpenCV graph-segmentation baseline on the same mosaics).
name: follow_dirt_path
seed: 1
frames: 4000          # upper bound; the navigation loop stops at the path's end
backend: sim

terrain:
  base:
    type: grass
  size_m: [20.0, 10.0]
  resolution_m: 0.004
  regions:
    - {type: path, surface: dirt, width_m: 1.0, amplitude_m: 1.0, wavelength_m: 10.0}
    - {type: patch, surface: gravel, center_m: [5.0, -1.25], radius_m: 0.5}
    - {type: patch, surface: gravel, center_m: [12.0, 2.05], radius_m: 0.5}
    - {type: patch, surface: gravel, center_m: [16.5, -2.35], radius_m: 0.5}

sensor:
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10}
  laser: {power_mw: 1.0, wavelength_nm: 650, stripes: 1}

lighting:
  sun: {irradiance_w_m2: 0}

platform:
  speed_m_s: 0.2
  start_x_m: 2.5      # on the path's crest: centre y = 1.0 m, heading along +x
  start_y_m: 1.0
  start_heading_deg: 0.0
  jitter: {vertical_std_m: 0, roll_std_deg: 0}

processing:
  # The measuring settings of quickstart.yaml (red-minus-green difference, Gaussian stripe
  # centres, rows of confidence < 0.5 dropped): with the paper's red-channel maximum the
  # missed rows become random heights and the dirt path measures as rough.
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: true
  weak_row_confidence: 0.5
  running_average_frames: 20

navigation:
  enabled: true
