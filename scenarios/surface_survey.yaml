# The paper's Fig. 3: multiscale std of seven surfaces, each averaged over 240 frames,
# measured and true on one log-log plot (figures/surface_survey.png), plus surface
# classification of every frame's 20-frame running average against the template database
# (assets/templates/surfaces_mixed.yaml: six light/exposure/head conditions, seeds
# 900001-900006, scenarios/plans/templates_mixed.yaml; this run is seed 1) on
# roughness + colour; the report gives the roughness-alone accuracy beside it
# (classification.alternative).
#
# One run drives over seven strips, 2.4 m each (240 frames at 0.1 m/s and 10 fps): the
# laser plane sits 0.27 m ahead of the robot origin, so with start_x_m 0.2 strip i covers
# the stripe's positions of frames 240 i .. 240 (i + 1). The base (smooth) is the first.
#
#   roughscan run scenarios/surface_survey.yaml
name: surface_survey
seed: 1
frames: 1680
backend: sim

terrain:
  base:
    type: smooth
  # 0.4 m across: the image sees +-0.16 m of ground across travel at its far edge
  # (docs/experiments.md, Timing); 0.6 m cost a third more terrain build for nothing.
  size_m: [18.0, 0.4]
  resolution_m: 0.001
  regions:
    - {type: strip, surface: dirt,          x_from_m: 2.87,  x_to_m: 5.27}
    - {type: strip, surface: grass,         x_from_m: 5.27,  x_to_m: 7.67}
    - {type: strip, surface: mulch,         x_from_m: 7.67,  x_to_m: 10.07}
    - {type: strip, surface: gravel,        x_from_m: 10.07, x_to_m: 12.47}
    - {type: strip, surface: coarse_gravel, x_from_m: 12.47, x_to_m: 14.87}
    - {type: strip, surface: rough_paper,   x_from_m: 14.87, x_to_m: 18.0}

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
  survey: true

# The paper's criterion (docs/experiments.md): classification >= 95 % over the seven
# classes on 20-frame averages, on seeds the templates were not built on.
checks:
  - {metric: classification.accuracy, op: ge, threshold: 0.95, why: "classification >= 95 % (roughness + colour)"}
