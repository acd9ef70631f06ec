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
      runs: 7
   -
      name: sun600_elev60
      set:
         - "lighting.sun.irradiance_w_m2=600"
         - "lighting.sun.elevation_deg=60"
         - "sensor.laser.power_mw=50"
      runs: 7
   -
      name: sun800_filter
      set:
         - "lighting.sun.irradiance_w_m2=800"
         - "sensor.laser.power_mw=50"
         - "sensor.camera.bandpass_nm=10"
      runs: 7
   -
      name: sun450_elev25_target025
      set:
         - "lighting.sun.irradiance_w_m2=450"
         - "lighting.sun.elevation_deg=25"
         - "sensor.laser.power_mw=50"
         - "sensor.camera.exposure_control.target=0.25"
      runs: 7
   -
      name: shade_head80_target060_jitter
      set:
         - "sensor.camera.exposure_control.target=0.6"
         - "platform.jitter.vertical_std_m=0.0005"
         - "platform.jitter.pitch_std_deg=0.2"
         - "head_height_scale=0.8"
      runs: 7
confidence_temperatures:
   -
      distance: gaussian
      colour: 0
      colour_weight: 1.
      min_log_spread: 5.0000000000000003e-02
      temperature: 6.5962720798753978e+00
      signatures: 1672
      held_out_accuracy: 9.1387559808612440e-01
      held_out: condition
      unknown_mean_z2: 8.1215526264876033e+01
   -
      distance: gaussian
      colour: 1
      colour_weight: 1.
      min_log_spread: 5.0000000000000003e-02
      temperature: 6.9279848882000197e+00
      signatures: 1672
      held_out_accuracy: 9.6112440191387560e-01
      held_out: condition
      unknown_mean_z2: 6.4976855611604392e+01
   -
      distance: z
      colour: 0
      colour_weight: 1.
      min_log_spread: 5.0000000000000003e-02
      temperature: 3.5530390348568517e+00
      signatures: 1672
      held_out_accuracy: 8.9712918660287078e-01
      held_out: condition
      unknown_mean_z2: 8.1215526264876033e+01
   -
      distance: z
      colour: 1
      colour_weight: 1.
      min_log_spread: 5.0000000000000003e-02
      temperature: 4.5114700590767969e+00
      signatures: 1672
      held_out_accuracy: 9.2942583732057416e-01
      held_out: condition
      unknown_mean_z2: 6.4976855611604392e+01
   -
      distance: euclidean
      colour: 0
      colour_weight: 1.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.3682710305618615e-01
      signatures: 1672
      held_out_accuracy: 9.3959330143540665e-01
      held_out: condition
      unknown_mean_z2: 8.1215526264876033e+01
   -
      distance: euclidean
      colour: 1
      colour_weight: 1.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.3168920170177190e-01
      signatures: 1672
      held_out_accuracy: 9.4377990430622005e-01
      held_out: condition
      unknown_mean_z2: 6.4976855611604392e+01
colour_features:
   - log_rg
   - log_bg
built_with: "roughscan templates build scenarios/plans/templates_mixed.yaml --roughness corrected-median --colour-features log_rg,log_bg"
seeds:
   - "900001"
templates:
   # smooth: std (mm) per scale 0.1, 0.1, 0.1, 0.100082, 0.10618, 0.120912, 0.147298, 0.162664
   -
      class: smooth
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8420680743952310e+01,
          -1.8420680743952310e+01, -1.8420680743952310e+01,
          -1.8419037674619918e+01, -1.8300747661238862e+01,
          -1.8040903037685300e+01, -1.7646104444995832e+01,
          -1.7447651386561851e+01 ]
      ln_variance_std: [ 1.2821623197096711e-06, 1.2821623197096711e-06,
          1.2821623197096711e-06, 9.2213350414231711e-03,
          1.2985865124482668e-01, 2.1594753934930777e-01,
          2.7287581748722689e-01, 2.5057099529421833e-01 ]
      colour_mean: [ 1.5212723410623924e-01, -2.2686009988189260e-01 ]
      colour_std: [ 5.8287825029956454e-03, 5.6036393037798447e-03 ]
   # dirt: std (mm) per scale 0.21133, 0.371642, 0.511025, 0.733327, 0.904068, 1.03302, 1.19076, 1.28792
   -
      class: dirt
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.6924175004391675e+01,
          -1.5795160012789758e+01, -1.5158184330969210e+01,
          -1.4435838695265570e+01, -1.4017210916874598e+01,
          -1.3750545164203841e+01, -1.3466326003126801e+01,
          -1.3309458712502591e+01 ]
      ln_variance_std: [ 2.7969523267429952e-01, 1.8638225658821089e-01,
          1.7288394167682256e-01, 1.5353770652655216e-01,
          1.5038832391837192e-01, 1.7491323201269199e-01,
          2.8305414325693784e-01, 3.6319746816673898e-01 ]
      colour_mean: [ 1.9091073062393107e-01, -2.3509777180805652e-01 ]
      colour_std: [ 7.3881338280033532e-03, 4.9680442429798832e-03 ]
   # grass: std (mm) per scale 9.90944, 16.5097, 19.2824, 24.4375, 26.9986, 28.1139, 29.2742, 29.8276
   -
      class: grass
      runs: 0
      signatures: 232
      ln_variance_mean: [ -9.2285340572508652e+00,
          -8.2076114017092010e+00, -7.8971288631140464e+00,
          -7.4232706983498531e+00, -7.2239406448129788e+00,
          -7.1429842079043881e+00, -7.0621002581760424e+00,
          -7.0246436701403612e+00 ]
      ln_variance_std: [ 3.9483155795584080e-01, 3.5650370382899554e-01,
          5.0044980949514983e-01, 1.0888150852057743e-01,
          7.8714577750415266e-02, 9.1449899996742412e-02,
          9.8957820321337084e-02, 9.9924390875520172e-02 ]
      colour_mean: [ -1.7541796889017144e-01, -3.0781873151305444e-01 ]
      colour_std: [ 1.6523125244567730e-01, 1.9168858976698763e-01 ]
   # mulch: std (mm) per scale 8.92124, 11.3619, 12.2681, 12.7748, 12.8161, 12.9558, 13.2789, 14.1645
   -
      class: mulch
      runs: 0
      signatures: 240
      ln_variance_mean: [ -9.4386405484580358e+00,
          -8.9549857909221178e+00, -8.8015135031967606e+00,
          -8.7205642887392116e+00, -8.7141132868072759e+00,
          -8.6924267540992641e+00, -8.6431632516783807e+00,
          -8.5140377488345980e+00 ]
      ln_variance_std: [ 2.6558019303104347e-01, 2.6102494213466054e-01,
          2.7612207912166298e-01, 3.0735948054419759e-01,
          3.5918604984284153e-01, 3.8236949374206947e-01,
          3.5040101187666861e-01, 2.8398062021487791e-01 ]
      colour_mean: [ 2.5117468660168024e-01, -3.2974693837945040e-01 ]
      colour_std: [ 1.6724851826654938e-02, 1.5572104038972580e-02 ]
   # gravel: std (mm) per scale 0.534088, 0.882574, 1.03337, 1.17228, 1.25957, 1.30946, 1.34775, 1.38618
   -
      class: gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.5069901246173677e+01,
          -1.4065336843171529e+01, -1.3749866759508320e+01,
          -1.3497603780736855e+01, -1.3353963036100147e+01,
          -1.3276279272255911e+01, -1.3218630560654516e+01,
          -1.3162402814980556e+01 ]
      ln_variance_std: [ 1.3363535436852219e+00, 9.6894465145290198e-01,
          8.3835086362522704e-01, 7.4872469304604872e-01,
          6.9601104567920347e-01, 6.6936791929895545e-01,
          6.6635471656779521e-01, 7.5100781669463146e-01 ]
      colour_mean: [ 3.0438936457028637e-02, -3.9875519009211428e-02 ]
      colour_std: [ 5.4550464763441940e-03, 7.5010348185510622e-03 ]
   # coarse_gravel: std (mm) per scale 0.105815, 0.290841, 0.4972, 0.841256, 1.12043, 1.28489, 1.4198, 1.52473
   -
      class: coarse_gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8307631286319843e+01,
          -1.6285466876946888e+01, -1.5213037167751706e+01,
          -1.4161229923242596e+01, -1.3588081193760276e+01,
          -1.3314160158915932e+01, -1.3114476227870353e+01,
          -1.2971869434237387e+01 ]
      ln_variance_std: [ 1.3421889104330809e-01, 1.7239575062323323e-01,
          1.5295266428969514e-01, 1.4082283586546396e-01,
          1.9200446771672963e-01, 2.2638082547848726e-01,
          2.5312059999917025e-01, 2.3496004790579755e-01 ]
      colour_mean: [ 3.1118851808347996e-02, -4.2240960878633611e-02 ]
      colour_std: [ 2.3397449156710619e-03, 1.8714485679599796e-03 ]
   # rough_paper: std (mm) per scale 0.167397, 0.377183, 0.52768, 0.697022, 0.815363, 0.876469, 0.913828, 0.945443
   -
      class: rough_paper
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7390283657609451e+01,
          -1.5765558337818254e+01, -1.5094041023424118e+01,
          -1.4537387656106189e+01, -1.4223754799963006e+01,
          -1.4079218547509791e+01, -1.3995736192171425e+01,
          -1.3927713474707859e+01 ]
      ln_variance_std: [ 1.6406199993969325e-01, 1.5206160498117277e-01,
          1.3594002857358331e-01, 1.3740964596590063e-01,
          1.7177253952899726e-01, 1.5915176303614051e-01,
          1.3781528734222426e-01, 1.3274074471726474e-01 ]
      colour_mean: [ 6.2246120559688312e-03, -1.9902808016640103e-02 ]
      colour_std: [ 2.4800704497592477e-03, 2.9041169513483464e-03 ]
