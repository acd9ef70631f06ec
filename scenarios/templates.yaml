# Base scenario of `roughscan templates build` (docs/templates.md): one run per surface
# class and template seed, on a terrain of that class alone (the build replaces
# terrain.base.type, clears terrain.regions and sets the seed). Everything else is what
# the evaluation scenarios use (surface_survey.yaml, dirt_path_crossing.yaml): the paper's
# head, shade, 0.1 m/s, 8 scales, least squares, 20-frame average, and the experiments'
# stripe processing (red-minus-green difference, Gaussian centre, all rows kept).
#
#   roughscan templates build scenarios/templates.yaml --out assets/templates/surfaces.yaml
#
# The database for the paper's processing (red channel, maximum per row):
#   roughscan templates build scenarios/templates.yaml \
#     --out assets/templates/surfaces_paper.yaml \
#     --set processing.stripe_signal=red --set processing.extraction=max --set processing.despike=none
#
# Template seeds: 900001-900004 (the default of --seeds). Evaluation seeds are below
# 900000; `roughscan run` refuses to classify on a seed the database lists.
name: templates
seed: 900001
frames: 120
backend: sim

terrain:
  base:
    type: smooth          # replaced per class
  size_m: [2.1, 0.6]      # 1.2 m of travel plus the camera's view ahead (0.6 m)
  resolution_m: 0.001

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
  # maximum: --set processing.stripe_signal=red --set processing.extraction=max --set processing.despike=none
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: false
  # Isolated spikes (a row whose centre landed off the stripe, tens of mm away) are
  # replaced by the median of their 3 + 3 neighbour rows (Hampel, 3 robust sigmas, at
  # least 3.6 mm; core/profile_despiker.hpp, docs/experiments.md). Occlusion runs stay.
  despike: hampel
  running_average_frames: 20

# The classifier setting the build calibrates (the temperature, the unknown threshold and
# the confidence model are fitted for exactly this setting; the evaluation scenarios use
# the same): colour weighs 3 against roughness (docs/templates.md, "What ships": chosen on
# the development seed 800001 of the transfer plan, where low sun makes mulch measure as
# rough as grass and only the colour still tells them apart).
classification:
  colour_weight: 3.0
