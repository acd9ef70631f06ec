# follow_dirt_path in full sun (1000 W/m², elevation 60 degrees): the paper's 1 mW stripe
# is found on no row there (docs/studies.md, "Laser power x sun x band-pass filter x
# stripes"), so the head carries the laser the physics needs: one 50 mW stripe behind a
# 10 nm band-pass filter at the laser line (found on about 78 % of the visible rows in
# full sun in that study; weak rows are dropped). With the paper's head the robot now says
# that it cannot see the stripe and stops (navigation.degradation, docs/navigation.md):
#   roughscan run scenarios/follow_dirt_path_sun.yaml --set sensor.laser.power_mw=1 \
#     --set sensor.camera.bandpass_nm=0
name: follow_dirt_path_sun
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
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10, bandpass_nm: 10}
  laser: {power_mw: 50.0, wavelength_nm: 650, stripes: 1}

lighting:
  sun: {irradiance_w_m2: 1000, elevation_deg: 60}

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
