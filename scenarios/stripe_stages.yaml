# The paper's Fig. 2: the stages of elevation-profile extraction on one frame
# (figures/stripe_stages.png): (a) the captured frame with the stripe search window,
# (b) the differenced plane (red minus green here; the paper's red channel with the --set
# line below), the previous frame moved by the measured ground motion, (c) the extracted
# elevation profile, (d) the profile with the least-squares trend over the whole width
# removed; (c) and (d) beside the simulator's true profile. A short run on gravel, frame
# 10 kept.
#
#   roughscan run scenarios/stripe_stages.yaml
name: stripe_stages
seed: 1
frames: 12
backend: sim

terrain:
  base:
    type: gravel
  size_m: [1.2, 0.6]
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
  # Beyond the paper, as in the other experiments (docs/experiments.md, "Measurement
  # settings"): difference of the red-minus-green plane, Gaussian stripe centre. The
  # paper's stages: --set processing.stripe_signal=red --set processing.extraction=max --set processing.despike=none
  stripe_signal: red-green
  extraction: gaussian
  reject_weak_rows: false
  # Isolated spikes (a row whose centre landed off the stripe, tens of mm away) are
  # replaced by the median of their 3 + 3 neighbour rows (Hampel, 3 robust sigmas, at
  # least 3.6 mm; core/profile_despiker.hpp, docs/experiments.md). Occlusion runs stay.
  despike: hampel
  running_average_frames: 20

experiment:
  stages_frame: 10
