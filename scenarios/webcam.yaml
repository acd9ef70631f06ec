# A consumer webcam instead of the paper's camera: 1280 x 960 through a 3.1 mm f/2 lens
# (60 degree field of view), 2.8 um pixels behind an RGGB Bayer mosaic, fixed focus at 2 m,
# frames delivered as MJPEG, and a 2 mm, 15 mW line laser whose stripe saturates. The
# simulated camera shows what such a camera shows (docs/simulator.md, "What a real camera
# adds"): speckle on the stripe, the defocus of a fixed-focus lens at 0.4 m, charge
# blooming out of the saturated line, and the block artefacts and 4:2:0 chroma of JPEG.
# The red stripe on the camera's image is 8-12 px wide, like the lines of real webcam scanners
# (flat-topped where it saturates; the stripe-aware exposure keeps its peak at 0.8). The 2 mm
# sheet lights a band of the ground 2 mm along travel, whose centre of gravity (`cog`) smooths
# gravel's relief (about 11 % low); `apex` takes the line's level-set midpoints to zero width,
# where the sheet's centre plane meets the ground (docs/roughness.md, "A consumer webcam", scores
# every extraction on dirt, gravel and rough paper; "Why gravel reads low on the webcam"):
#   roughscan run scenarios/webcam.yaml --set terrain.base.type=gravel \
#     --set processing.extraction=cog
name: webcam
seed: 1
frames: 60
backend: sim

terrain:
  base:
    type: dirt
  size_m: [1.6, 1.0]
  resolution_m: 0.001

sensor:
  camera:
    width_px: 1280
    height_px: 960
    focal_px: 1108       # 60 degree horizontal field of view
    fps: 10
    f_number: 2.0
    pixel_pitch_m: 2.8e-6
    full_well_e: 6000
    read_noise_e: 5
    bayer: true
    speckle: true
    focus_distance_m: 2.0
    blooming: 0.3
    pixel_format: mjpeg
    jpeg_quality: 80
  laser: {power_mw: 15.0, wavelength_nm: 650, stripes: 1, thickness_m: 0.002}

lighting:
  sun: {irradiance_w_m2: 0}

platform:
  speed_m_s: 0.1
  start_x_m: 0.3
  jitter: {vertical_std_m: 0, roll_std_deg: 0}

processing:
  scales_m: [0.010, 0.020, 0.030, 0.050, 0.075, 0.100, 0.140, 0.180]
  detrend: ls
  stripe_signal: red-green   # on these MJPEG frames drop_cancelled_rows (auto) drops the rows
                             # whose line the difference cancelled (docs/roughness.md)
  extraction: apex
  window_alignment_px: 0     # costs more than it gives on this 8-12 px line, even with its
                             # guard following the line (gravel, seed 21: -12.5 % with it,
                             # -10.6 % without; -26.7 % with the old 6 px guard;
                             # docs/hardware.md, "Processing defaults on the hw backend")
  reject_weak_rows: true
  weak_row_confidence: 0.6
  running_average_frames: 20
