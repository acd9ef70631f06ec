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
      temperature: 4.1651422551854811e+00
      signatures: 1679
      held_out_accuracy: 9.5771292435973798e-01
      held_out: condition
      unknown_mean_z2: 9.6077709886147886e+00
   -
      distance: gaussian
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 4.1420473544427736e+00
      signatures: 1679
      held_out_accuracy: 9.9106611078022633e-01
      held_out: condition
      unknown_mean_z2: 1.5028588820300996e+01
   -
      distance: z
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 3.2594838514011499e+00
      signatures: 1679
      held_out_accuracy: 9.3567599761762954e-01
      held_out: condition
      unknown_mean_z2: 9.6077709886147886e+00
   -
      distance: z
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.0027804711487236e+00
      signatures: 1679
      held_out_accuracy: 9.8272781417510424e-01
      held_out: condition
      unknown_mean_z2: 1.5028588820300996e+01
   -
      distance: euclidean
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.2297754358982474e-01
      signatures: 1679
      held_out_accuracy: 9.5235259082787371e-01
      held_out: condition
      unknown_mean_z2: 6.9399512017207371e+01
   -
      distance: euclidean
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 1.6113251288928118e-01
      signatures: 1679
      held_out_accuracy: 9.7498511018463374e-01
      held_out: condition
      unknown_mean_z2: 3.9667038937222706e+01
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
   # smooth: std (mm) per scale 0.1, 0.1, 0.1, 0.100001, 0.102255, 0.110254, 0.128158, 0.1421
   -
      class: smooth
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8420680743952310e+01,
          -1.8420680743952310e+01, -1.8420680743952310e+01,
          -1.8420664741770921e+01, -1.8376080195138510e+01,
          -1.8225443691910684e+01, -1.7924497586571132e+01,
          -1.7717965852937603e+01 ]
      ln_variance_std: [ 9.8370275473800242e-02, 9.8370275473800242e-02,
          9.8370275473800242e-02, 9.8338724816981055e-02,
          7.7726826580215819e-02, 1.2987541157563157e-01,
          2.4365433017427929e-01, 3.0672820254308453e-01 ]
      ln_variance_common_std: 1.0753450497707998e-01
      colour_mean: [ 1.5214228921391146e-01, -2.2683700614072197e-01 ]
      colour_std: [ 5.8271769755746800e-03, 5.5800332259095236e-03 ]
   # dirt: std (mm) per scale 0.192064, 0.346503, 0.472755, 0.682874, 0.86416, 1.0028, 1.19492, 1.33682
   -
      class: dirt
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7115367292016593e+01,
          -1.5935237218891883e+01, -1.5313865778645988e+01,
          -1.4578399344330469e+01, -1.4107504816901891e+01,
          -1.3809921203044150e+01, -1.3459349982232498e+01,
          -1.3234925209075755e+01 ]
      ln_variance_std: [ 1.1446382351575732e-01, 1.2338262681324971e-01,
          1.0729741519847734e-01, 1.0866643171308372e-01,
          1.1089445342254833e-01, 1.4856802030244962e-01,
          2.1545650712952374e-01, 2.9086488369291302e-01 ]
      ln_variance_common_std: 1.5041506039673838e-01
      colour_mean: [ 1.9112260220551086e-01, -2.3542859319994378e-01 ]
      colour_std: [ 7.2089779849555391e-03, 4.8813060914921387e-03 ]
   # grass: std (mm) per scale 10.2443, 16.2008, 20.0219, 23.9182, 26.0268, 26.9214, 27.7755, 28.3154
   -
      class: grass
      runs: 0
      signatures: 239
      ln_variance_mean: [ -9.1620700748909076e+00,
          -8.2453856959973653e+00, -7.8218566497217523e+00,
          -7.4662347014337751e+00, -7.2972576547682468e+00,
          -7.2296684363305088e+00, -7.1671992118524610e+00,
          -7.1287012858735457e+00 ]
      ln_variance_std: [ 1.7558712610128555e-01, 1.9266660777638273e-01,
          1.0531820496654394e-01, 2.0232807700060709e-01,
          6.6767723847451763e-02, 7.6812277134446813e-02,
          7.5586222589290805e-02, 6.7263798323418084e-02 ]
      ln_variance_common_std: 1.2418915174554153e-01
      colour_mean: [ -1.2718053769734311e-01, -3.0516923635343357e-01 ]
      colour_std: [ 1.5958988184282313e-01, 1.9019747649332677e-01 ]
   # mulch: std (mm) per scale 8.00913, 10.1209, 10.8818, 11.4733, 11.8021, 11.9185, 12.1676, 12.726
   -
      class: mulch
      runs: 0
      signatures: 240
      ln_variance_mean: [ -9.6543475239245069e+00,
          -9.1863136858491341e+00, -9.0413181102221003e+00,
          -8.9354705429141283e+00, -8.8789489320091199e+00,
          -8.8593200967234402e+00, -8.8179548264308902e+00,
          -8.7282204583087672e+00 ]
      ln_variance_std: [ 1.8755992643417635e-01, 1.8851784821590933e-01,
          1.8442331523079825e-01, 1.9152853536091338e-01,
          2.1200955288058457e-01, 2.2116981411047390e-01,
          2.0545952127230011e-01, 1.7820046798012493e-01 ]
      ln_variance_common_std: 4.5981731332635473e-01
      colour_mean: [ 2.6138116681986578e-01, -3.4549051612809106e-01 ]
      colour_std: [ 1.5571480366357674e-02, 1.5196309940277205e-02 ]
   # gravel: std (mm) per scale 0.534412, 0.875393, 1.03451, 1.15861, 1.23865, 1.2869, 1.3335, 1.40298
   -
      class: gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.5068685661596261e+01,
          -1.4081674162455034e+01, -1.3747661203259407e+01,
          -1.3521065219347340e+01, -1.3387465221658207e+01,
          -1.3311036587264633e+01, -1.3239891542479011e+01,
          -1.3138308527126592e+01 ]
      ln_variance_std: [ 7.1654204645675912e-01, 4.7709554050773212e-01,
          3.6149170046343965e-01, 3.2633754002409537e-01,
          3.1270360868459268e-01, 3.3132785940520287e-01,
          3.3864650804505830e-01, 3.4435916161985342e-01 ]
      ln_variance_common_std: 6.0119470521988383e-01
      colour_mean: [ 3.0318226148384034e-02, -3.9588887685956829e-02 ]
      colour_std: [ 5.6020124912432891e-03, 7.8274987710262207e-03 ]
   # coarse_gravel: std (mm) per scale 0.107421, 0.29911, 0.513652, 0.8747, 1.15645, 1.33867, 1.48643, 1.56583
   -
      class: coarse_gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8277500587021184e+01,
          -1.6229396406884714e+01, -1.5147927488867701e+01,
          -1.4083258292199881e+01, -1.3524793960565894e+01,
          -1.3232152364703554e+01, -1.3022753283047447e+01,
          -1.2918676108429702e+01 ]
      ln_variance_std: [ 1.8991686915114886e-01, 2.3076384377494150e-01,
          2.2728129366187905e-01, 1.6067690168656429e-01,
          1.4141914333669500e-01, 1.7565223257552984e-01,
          2.0083263982755331e-01, 2.0208375704920736e-01 ]
      ln_variance_common_std: 1.0334669445916771e-01
      colour_mean: [ 3.1145569259205530e-02, -4.2228639501109652e-02 ]
      colour_std: [ 2.3334044490895154e-03, 1.8800054072985138e-03 ]
   # rough_paper: std (mm) per scale 0.167674, 0.374226, 0.514524, 0.684326, 0.783584, 0.83757, 0.891528, 0.937642
   -
      class: rough_paper
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7386973842030802e+01,
          -1.5781299267209814e+01, -1.5144535167066335e+01,
          -1.4574151815608522e+01, -1.4303263515938246e+01,
          -1.4170010249340644e+01, -1.4045148479692619e+01,
          -1.3944285559886499e+01 ]
      ln_variance_std: [ 1.4940132615744106e-01, 1.5571342798921961e-01,
          1.7392355453666206e-01, 1.7393922836534997e-01,
          1.8793436178205847e-01, 1.9791926952196998e-01,
          1.7501329979158925e-01, 1.5958797657483675e-01 ]
      ln_variance_common_std: 1.0351604574863615e-01
      colour_mean: [ 6.1638038618016524e-03, -1.9748645366675109e-02 ]
      colour_std: [ 2.5681252575003948e-03, 3.1172154334559812e-03 ]
