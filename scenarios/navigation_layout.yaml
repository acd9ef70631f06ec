# follow_dirt_path on a seeded layout (docs/navigation.md, "Layouts"): a 0.8-1.2 m dirt
# path whose centre line is a smooth random curve with bends down to min_bend_radius_m,
# seeded gravel, mulch and rock patches beside it and rocks reaching into its edges, on a
# 14 m x 8 m lawn. The layout and the start pose (on the centre line at x = 2 m, along it)
# come from the seed (terrain.regions.0.layout_seed pins the layout alone); the robot's
# path end is 12.35 m, about 10.3 m of path from the start.
#   roughscan run scenarios/navigation_layout.yaml --seed 3
#   roughscan run scenarios/navigation_layout.yaml --set terrain.regions.0.min_bend_radius_m=1
# The robot follows the path's centre line (navigation.follow, docs/navigation.md).
# The benchmark: scenarios/sweeps/navigation_layouts.yaml.
name: navigation_layout
seed: 1
frames: 4000          # upper bound; the navigation loop stops at the path's end
backend: sim

terrain:
  base:
    type: grass
  size_m: [14.0, 8.0]
  resolution_m: 0.004
  regions:
    - {type: path, surface: dirt, centre_line: random, min_bend_radius_m: 2.0,
       width_range_m: [0.8, 1.2], patches: 6, obstacles: 2}

sensor:
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10}
  laser: {power_mw: 1.0, wavelength_nm: 650, stripes: 1}

lighting:
  sun: {irradiance_w_m2: 0}

platform:
  speed_m_s: 0.2
  start_x_m: 2.0
  start_on_path: true   # start_y_m and start_heading_deg from the drawn centre line
  jitter: {vertical_std_m: 0, roll_std_deg: 0}

processing:
  # The measuring settings of follow_dirt_path.yaml.
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: true
  weak_row_confidence: 0.5
  running_average_frames: 20

navigation:
  enabled: true
  # Following the centre line (docs/navigation.md, "Following the centre line"): pure
  # pursuit on the traced centre line of the traversable region, re-traced every drive
  # frame; the survey looks toward the bend the line goes into, wide when it lost the line.
  follow: {enabled: true}
