# The paper's Fig. 4: the robot crosses a dirt path in a lawn; the path lies under the
# stripe from 0.5 m to 0.8 m of travel (the laser plane is 0.27 m ahead of the robot
# origin, start_x_m 0.2: the strip spans x 0.97 .. 1.27 m). Plotted: std at the 100 mm
# scale, 20-frame running average, against distance, measured and true, with the true
# path edges (figures/edge_crossing.png). Scored: the two edges located by the
# change-point rule (a two-edge step seen through the 20-frame running average, fitted by
# least squares to the measured 20-frame curve at 100 mm; core/change_point.hpp,
# docs/experiments.md) against the class map's edges (boundary.edge_error_m; they must
# lie within +-5 cm).
#
#   roughscan run scenarios/dirt_path_crossing.yaml
name: dirt_path_crossing
seed: 1
frames: 130
backend: sim

terrain:
  base:
    type: grass
  size_m: [2.4, 0.6]
  resolution_m: 0.001
  regions:
    - {type: strip, surface: dirt, x_from_m: 0.97, x_to_m: 1.27}

sensor:
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10}
  laser: {power_mw: 1.0, wavelength_nm: 650, stripes: 1}

lighting:
  sun: {irradiance_w_m2: 0}

platform:
  speed_m_s: 0.1
  start_x_m: 0.2
  # The head rides level: with follow_terrain true this build's simulator aborts on dirt
  # and grass (Embree: invalid ray from the wheel model), see docs/experiments.md.
  follow_terrain: false

processing:
  scales_m: [0.010, 0.020, 0.030, 0.050, 0.075, 0.100, 0.140, 0.180]
  detrend: ls
  # Beyond the paper (docs/experiments.md, "Measurement settings"): the frame difference
  # on the red-minus-green plane and a Gaussian sub-pixel stripe centre; rows are kept
  # (rejecting weak rows leaves grass without a measurement). The paper's red channel and
  # maximum, with the templates built for them (paths in --set are relative to the
  # working directory; run from the repository root):
  #   --set processing.stripe_signal=red --set processing.extraction=max
  #   --set processing.despike=none --set classification.templates=assets/templates/surfaces_paper.yaml
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: false
  # Isolated spikes (a row whose centre landed off the stripe, tens of mm away) are
  # replaced by the median of their 3 + 3 neighbour rows (Hampel, 3 robust sigmas, at
  # least 3.6 mm; core/profile_despiker.hpp, docs/experiments.md). Occlusion runs stay.
  despike: hampel
  running_average_frames: 20

classification:
  enabled: true
  # The mixed-condition database (docs/templates.md, "What ships"); the shade-only one
  # is assets/templates/surfaces.yaml.
  templates: ../assets/templates/surfaces_mixed.yaml
  distance: gaussian
  colour: true           # roughness + colour (the report gives roughness alone beside it)
  colour_weight: 3.0     # as the templates were calibrated (scenarios/templates.yaml)

experiment:
  edges: 2
  edge_scale_m: 0.100
  edge_tolerance_m: 0.05

# The criterion stated above: both path edges within +-5 cm of the class map's.
checks:
  - {metric: boundary.max_abs_edge_error_m, op: le, threshold: 0.05, why: "path edges within +-5 cm"}
