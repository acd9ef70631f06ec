# The robust-detrending settle study (issue 4; docs/roughness.md): grass occludes the stripe
# on many rows (the paper's random positions) and the head bounces (vertical jitter per
# frame), so single-frame roughness is noisy. The running average spans the
# whole run (running_average_frames = frames), so it is the cumulative mean of the per-frame
# variances; the study counts the frames it needs to stay within 10 % of its final value,
# for each detrender:
#
#   for d in ls huber tukey theil-sen; do
#     roughscan run scenarios/robust_settle.yaml --set processing.detrend=$d --out out/settle_$d
#   done
#   /usr/bin/python3 scripts/settle_study.py out/settle_ls out/settle_huber out/settle_tukey out/settle_theil-sen
#
# Not tuned: the surface, jitter and frame count were fixed before the first run.
name: robust_settle
seed: 7
frames: 150
backend: sim

terrain:
  base:
    type: grass
  size_m: [2.0, 0.6]
  resolution_m: 0.001

sensor:
  camera: {width_px: 320, height_px: 240, focal_px: 450, fps: 10}
  laser: {power_mw: 1.0, wavelength_nm: 650, stripes: 1}

lighting:
  sun: {irradiance_w_m2: 0}

platform:
  speed_m_s: 0.1
  start_x_m: 0.2
  follow_terrain: false
  # Bounce plus the roll and pitch jitter planned before the first run (session 1 had
  # them off while the simulator aborted in Embree with them on grass and gravel).
  jitter: {vertical_std_m: 0.002, roll_std_deg: 1.5, pitch_std_deg: 0.5}

processing:
  detrend: ls
  extraction: max
  running_average_frames: 150
