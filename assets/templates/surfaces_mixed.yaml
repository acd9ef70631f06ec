%YAML:1.0
---
# roughscan surface templates: per class, mean and spread of ln(variance / 1 m^2) of the running-averaged multiscale signature (docs/templates.md)
format: roughscan-surface-templates
version: 2
scales_m: [ 1.0000000000000000e-02, 2.0000000000000000e-02,
    2.9999999999999999e-02, 5.0000000000000003e-02,
    7.4999999999999997e-02, 1.0000000000000001e-01,
    1.4000000000000001e-01, 1.7999999999999999e-01 ]
running_average_frames: 20
detrend: ls
extraction: gaussian
stripe_signal: red-green
reject_weak_rows: 0
weak_row_confidence: 2.0000000000000001e-01
despike: hampel
despike_half_width_rows: 3
despike_threshold: 3.
despike_floor_m: 1.1999999999999999e-03
roughness_signature: corrected-median
roughness_floor_m2: 1.0000000000000000e-08
conditions:
   -
      name: shade
      set:
         []
      runs: 7
   -
      name: sun150_head120
      set:
         - "lighting.sun.irradiance_w_m2=150"
         - "sensor.laser.power_mw=30"
         - "head_height_scale=1.2"
         - "seeds=900002"
      runs: 7
   -
      name: sun600_elev60
      set:
         - "lighting.sun.irradiance_w_m2=600"
         - "lighting.sun.elevation_deg=60"
         - "sensor.laser.power_mw=50"
         - "seeds=900003"
      runs: 7
   -
      name: sun800_filter
      set:
         - "lighting.sun.irradiance_w_m2=800"
         - "sensor.laser.power_mw=50"
         - "sensor.camera.bandpass_nm=10"
         - "seeds=900004"
      runs: 7
   -
      name: sun450_elev25_target025
      set:
         - "lighting.sun.irradiance_w_m2=450"
         - "lighting.sun.elevation_deg=25"
         - "sensor.laser.power_mw=50"
         - "sensor.camera.exposure_control.target=0.25"
         - "seeds=900005"
      runs: 7
   -
      name: shade_head80_target060_jitter
      set:
         - "sensor.camera.exposure_control.target=0.6"
         - "platform.jitter.vertical_std_m=0.0005"
         - "platform.jitter.pitch_std_deg=0.2"
         - "head_height_scale=0.8"
         - "seeds=900006"
      runs: 7
confidence_temperatures:
   -
      distance: gaussian
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 3.5245807949897512e+00
      signatures: 1678
      held_out_accuracy: 9.7139451728247916e-01
      held_out: condition
      unknown_mean_z2: 9.4089419586064427e+00
   -
      distance: gaussian
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.2933792811207510e+00
      signatures: 1678
      held_out_accuracy: 1.
      held_out: condition
      unknown_mean_z2: 1.1572834681843176e+01
   -
      distance: z
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.6828527840011258e+00
      signatures: 1678
      held_out_accuracy: 8.9153754469606672e-01
      held_out: condition
      unknown_mean_z2: 9.4089419586064427e+00
   -
      distance: z
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 1.6493312171262426e+00
      signatures: 1678
      held_out_accuracy: 9.8986889153754465e-01
      held_out: condition
      unknown_mean_z2: 1.1572834681843176e+01
   -
      distance: euclidean
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.3006222341015209e-01
      signatures: 1678
      held_out_accuracy: 9.5411203814064360e-01
      held_out: condition
      unknown_mean_z2: 1.9991149038940346e+01
   -
      distance: euclidean
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 1.8929119350252913e-01
      signatures: 1678
      held_out_accuracy: 9.7079856972586409e-01
      held_out: condition
      unknown_mean_z2: 3.1941197894440279e+01
colour_features:
   - log_rg
   - log_bg
built_with: "roughscan templates build scenarios/plans/templates_mixed.yaml --roughness corrected-median --colour-features log_rg,log_bg"
seeds:
   - "900001"
   - "900002"
   - "900003"
   - "900004"
   - "900005"
   - "900006"
templates:
   # smooth: std (mm) per scale 0.1, 0.1, 0.1, 0.100004, 0.102288, 0.110457, 0.128604, 0.142713
   -
      class: smooth
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8420680743952310e+01,
          -1.8420680743952310e+01, -1.8420680743952310e+01,
          -1.8420596091147747e+01, -1.8375441634645902e+01,
          -1.8221776506670395e+01, -1.7917540716108856e+01,
          -1.7709355630167746e+01 ]
      ln_variance_std: [ 9.6409442593007141e-02, 9.6409442593007141e-02,
          9.6409442593007141e-02, 9.6252711899314114e-02,
          7.8852816070083570e-02, 1.3077874297217154e-01,
          2.3911908352394945e-01, 3.0234863638966974e-01 ]
      ln_variance_common_std: 1.0539099981596040e-01
      colour_mean: [ 1.5214228921391146e-01, -2.2683700614072197e-01 ]
      colour_std: [ 5.8271769755746800e-03, 5.5800332259095236e-03 ]
   # dirt: std (mm) per scale 0.191341, 0.345874, 0.472039, 0.682387, 0.864187, 1.00319, 1.19619, 1.33692
   -
      class: dirt
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7122902397908014e+01,
          -1.5938873971213345e+01, -1.5316898795358387e+01,
          -1.4579827424040770e+01, -1.4107443135106081e+01,
          -1.3809148752125630e+01, -1.3457223912405350e+01,
          -1.3234767200599878e+01 ]
      ln_variance_std: [ 1.1587453961930891e-01, 1.2154637209297597e-01,
          1.0475901002366103e-01, 1.0819363708956314e-01,
          1.1111817869661791e-01, 1.4567018448775432e-01,
          2.0936774335308517e-01, 2.8677917761537414e-01 ]
      ln_variance_common_std: 1.4517707886901507e-01
      colour_mean: [ 1.9112260220551086e-01, -2.3542859319994378e-01 ]
      colour_std: [ 7.2089779849555391e-03, 4.8813060914921387e-03 ]
   # grass: std (mm) per scale 10.518, 16.6155, 19.8206, 23.1675, 26.2145, 27.0716, 27.8623, 28.3886
   -
      class: grass
      runs: 0
      signatures: 238
      ln_variance_mean: [ -9.1093355246348189e+00,
          -8.1948410492040438e+00, -7.8420669315350109e+00,
          -7.5300086809199689e+00, -7.2828839836673014e+00,
          -7.2185401458834511e+00, -7.1609643009317425e+00,
          -7.1235378734732482e+00 ]
      ln_variance_std: [ 1.9409121908565352e-01, 1.2626543423236075e-01,
          1.2676830985402224e-01, 3.9063038628453162e-01,
          5.9291743909137454e-02, 6.5823476809438702e-02,
          6.5687723472520915e-02, 6.0982898290647965e-02 ]
      ln_variance_common_std: 2.0369590967161455e-01
      colour_mean: [ -1.2600806260125269e-01, -3.0647278042159237e-01 ]
      colour_std: [ 1.5913634872499652e-01, 1.8978598469528812e-01 ]
   # mulch: std (mm) per scale 1.7673, 2.64403, 3.71984, 4.6586, 5.24267, 5.8853, 5.95787, 5.82889
   -
      class: mulch
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.2676603099766014e+01,
          -1.1870901197777538e+01, -1.1188148275738394e+01,
          -1.0738079768690129e+01, -1.0501849025387315e+01,
          -1.0270594814989643e+01, -1.0246085832001116e+01,
          -1.0289858344001182e+01 ]
      ln_variance_std: [ 1.5093634116642691e+00, 1.4649865186287976e+00,
          9.6291241539863648e-01, 8.1145959714364846e-01,
          7.0366142787290820e-01, 5.9910046535931383e-01,
          6.6120573582363273e-01, 7.8789565590833588e-01 ]
      ln_variance_common_std: 9.4952687573319339e-01
      colour_mean: [ 2.6138116681986578e-01, -3.4549051612809106e-01 ]
      colour_std: [ 1.5571480366357674e-02, 1.5196309940277205e-02 ]
   # gravel: std (mm) per scale 0.360074, 0.670491, 0.823667, 0.959813, 1.03094, 1.06112, 1.09652, 1.11477
   -
      class: gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.5858403944206540e+01,
          -1.4615000507098994e+01, -1.4203488806898379e+01,
          -1.3897544790116600e+01, -1.3754576157656233e+01,
          -1.3696856040491607e+01, -1.3631225972456880e+01,
          -1.3598209044825714e+01 ]
      ln_variance_std: [ 1.1380717134692171e-01, 9.9780750098744403e-02,
          9.0562090610526433e-02, 8.9027376317376422e-02,
          1.0497702880902400e-01, 1.1432213796675571e-01,
          1.0595458007779730e-01, 8.4795686937290157e-02 ]
      ln_variance_common_std: 6.1557135116746362e-02
      colour_mean: [ 3.0318226148384034e-02, -3.9588887685956829e-02 ]
      colour_std: [ 5.6020124912432891e-03, 7.8274987710262207e-03 ]
   # coarse_gravel: std (mm) per scale 0.1073, 0.299935, 0.515085, 0.874422, 1.15575, 1.33614, 1.48012, 1.55606
   -
      class: coarse_gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8279760557822311e+01,
          -1.6223892392770889e+01, -1.5142356171340543e+01,
          -1.4083894948636924e+01, -1.3526016012562998e+01,
          -1.3235937388381206e+01, -1.3031266480684176e+01,
          -1.2931199533568270e+01 ]
      ln_variance_std: [ 1.7573403050346639e-01, 2.3230723267289405e-01,
          2.2916470619102289e-01, 1.6356359044682675e-01,
          1.5124180857370423e-01, 1.7874655040143980e-01,
          2.0285994270658039e-01, 1.9510122105292738e-01 ]
      ln_variance_common_std: 1.0603904966183114e-01
      colour_mean: [ 3.1145569259205530e-02, -4.2228639501109652e-02 ]
      colour_std: [ 2.3334044490895154e-03, 1.8800054072985138e-03 ]
   # rough_paper: std (mm) per scale 0.167479, 0.372708, 0.51298, 0.681402, 0.78054, 0.833692, 0.887169, 0.933647
   -
      class: rough_paper
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7389300783975685e+01,
          -1.5789430553631167e+01, -1.5150549190291754e+01,
          -1.4582715250344787e+01, -1.4311048944659023e+01,
          -1.4179292506785634e+01, -1.4054950230118164e+01,
          -1.3952824161193258e+01 ]
      ln_variance_std: [ 1.5008117304869392e-01, 1.5628699829271531e-01,
          1.7322119250664095e-01, 1.7549076015949963e-01,
          1.8937547261716961e-01, 1.9986661710350886e-01,
          1.7919389914154260e-01, 1.6475303848385814e-01 ]
      ln_variance_common_std: 1.1136902245979875e-01
      colour_mean: [ 6.1638038618016524e-03, -1.9748645366675109e-02 ]
      colour_std: [ 2.5681252575003948e-03, 3.1172154334559812e-03 ]
