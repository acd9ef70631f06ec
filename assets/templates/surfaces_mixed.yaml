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
      temperature: 4.6759148626733325e+00
      signatures: 1668
      held_out_accuracy: 9.5563549160671468e-01
      held_out: condition
      unknown_mean_z2: 9.0435206418832816e+00
      confidence_logistic: [ 3.1053676121369855e-01,
          6.9033152405708165e-01, -8.5611888896840294e-01 ]
   -
      distance: gaussian
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 5.4506071247307055e+00
      signatures: 1668
      held_out_accuracy: 9.8860911270983209e-01
      held_out: condition
      unknown_mean_z2: 9.9348724093341492e+00
      confidence_logistic: [ -6.1921084522766092e+00,
          2.6404259136837358e+00, -1.5263214414954660e+00 ]
   -
      distance: z
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.6122809396870732e+00
      signatures: 1668
      held_out_accuracy: 9.4004796163069548e-01
      held_out: condition
      unknown_mean_z2: 9.0435206418832816e+00
      confidence_logistic: [ 1.3352642119926481e+00,
          3.4283596389989102e-01, -1.0541969556870612e+00 ]
   -
      distance: z
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.8479442772461612e+00
      signatures: 1668
      held_out_accuracy: 9.8441247002398080e-01
      held_out: condition
      unknown_mean_z2: 9.9348724093341492e+00
      confidence_logistic: [ -3.6411499114875792e+00,
          2.1445114080116814e+00, -2.3100071897149488e+00 ]
   -
      distance: euclidean
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.0841433814032020e-01
      signatures: 1668
      held_out_accuracy: 9.5683453237410077e-01
      held_out: condition
      unknown_mean_z2: 2.4308459120379982e+01
      confidence_logistic: [ 2.1972143372079787e+00,
          4.9109268951300206e-01, -3.4049287937503270e-01 ]
   -
      distance: euclidean
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 1.4154373121270977e-01
      signatures: 1668
      held_out_accuracy: 9.7781774580335734e-01
      held_out: condition
      unknown_mean_z2: 1.2508563479896910e+01
      confidence_logistic: [ 3.8939226394448099e+00,
          -1.6881165277726505e-02, -9.0158090608849306e-01 ]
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
   # smooth: std (mm) per scale 0.1, 0.1, 0.1, 0.1, 0.101933, 0.110422, 0.128371, 0.142299
   -
      class: smooth
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8420680743952310e+01,
          -1.8420680743952310e+01, -1.8420680743952310e+01,
          -1.8420680743952310e+01, -1.8382380744004259e+01,
          -1.8222400216504756e+01, -1.7921172538987150e+01,
          -1.7715157045091516e+01 ]
      ln_variance_std: [ 9.5495302165436044e-02, 9.5495302165436044e-02,
          9.5495302165436044e-02, 9.5495302165436044e-02,
          7.2480283193975301e-02, 1.2782315911544298e-01,
          2.4311331721254162e-01, 3.0531851294472162e-01 ]
      ln_variance_common_std: 1.0439169755839389e-01
      colour_mean: [ 1.5214175122717019e-01, -2.2683706118938671e-01 ]
      colour_std: [ 5.8276918323841064e-03, 5.5793061621598203e-03 ]
   # dirt: std (mm) per scale 0.192179, 0.348119, 0.473663, 0.682367, 0.861351, 1.00012, 1.19364, 1.33442
   -
      class: dirt
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7114168128923591e+01,
          -1.5925934281048759e+01, -1.5310027439508703e+01,
          -1.4579886836528678e+01, -1.4114016793340744e+01,
          -1.3815269718456458e+01, -1.3461501328254482e+01,
          -1.3238518105398535e+01 ]
      ln_variance_std: [ 1.1751718798105526e-01, 1.1225811532991463e-01,
          1.0670400095172439e-01, 1.0717795095128635e-01,
          1.0829974151283799e-01, 1.4620569409138157e-01,
          2.1064614435082032e-01, 2.8551322566875131e-01 ]
      ln_variance_common_std: 1.4413944277743754e-01
      colour_mean: [ 1.9108483694587031e-01, -2.3537795069761927e-01 ]
      colour_std: [ 7.2329044403288299e-03, 4.8771259175256522e-03 ]
   # grass: std (mm) per scale 10.3547, 18.3988, 20.5225, 24.4948, 27.6331, 27.8768, 28.9583, 29.5152
   -
      class: grass
      runs: 0
      signatures: 228
      ln_variance_mean: [ -9.1406342096752535e+00,
          -7.9909423598275415e+00, -7.7724678617549765e+00,
          -7.4185904176079998e+00, -7.1774784599256032e+00,
          -7.1599238416577622e+00, -7.0837949064950321e+00,
          -7.0456970935691787e+00 ]
      ln_variance_std: [ 4.3403090560649299e-01, 3.3742607454893458e-01,
          2.9964523597941861e-01, 2.2042505641360147e-01,
          9.7454345412888846e-02, 1.2810255009747931e-01,
          5.1483686459394454e-02, 5.6221368508252850e-02 ]
      ln_variance_common_std: 1.7437088257804120e-01
      colour_mean: [ -1.6759606484633921e-01, -3.1076872499435421e-01 ]
      colour_std: [ 1.6608461418169473e-01, 1.8531155273338396e-01 ]
   # mulch: std (mm) per scale 2.65189, 3.85357, 5.03004, 5.79014, 6.52888, 6.84142, 7.20927, 6.92477
   -
      class: mulch
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.1864965682412992e+01,
          -1.1117509574140952e+01, -1.0584654740080662e+01,
          -1.0303196907466438e+01, -1.0063038809369493e+01,
          -9.9695210598902992e+00, -9.8647748283774366e+00,
          -9.9453008238289193e+00 ]
      ln_variance_std: [ 8.6131013131554812e-01, 8.1479145872555137e-01,
          7.0680833458203873e-01, 7.2752133868359681e-01,
          7.4245378752976499e-01, 7.6745876850291805e-01,
          7.9293694406881687e-01, 8.3709539057929383e-01 ]
      ln_variance_common_std: 8.2769793609743203e-01
      colour_mean: [ 2.6040651588198332e-01, -3.4389789510074031e-01 ]
      colour_std: [ 1.6626868793076167e-02, 1.6843627762317532e-02 ]
   # gravel: std (mm) per scale 0.3589, 0.669484, 0.823166, 0.960436, 1.03089, 1.06152, 1.09482, 1.11379
   -
      class: gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.5864932031005825e+01,
          -1.4618006797199795e+01, -1.4204704926522947e+01,
          -1.3896246918424390e+01, -1.3754659789456021e+01,
          -1.3696105887609438e+01, -1.3634328847449586e+01,
          -1.3599980762859714e+01 ]
      ln_variance_std: [ 1.1190297563526395e-01, 1.0027143959985330e-01,
          8.8744455011507836e-02, 8.9326462331878298e-02,
          9.9262009566592230e-02, 1.0441791958417528e-01,
          9.6825257076001911e-02, 7.9868420082458896e-02 ]
      ln_variance_common_std: 6.2577117387135589e-02
      colour_mean: [ 3.0309949592666224e-02, -3.9577589098797890e-02 ]
      colour_std: [ 5.6120963199967656e-03, 7.8416225413663922e-03 ]
   # coarse_gravel: std (mm) per scale 0.107178, 0.299149, 0.514781, 0.874807, 1.15579, 1.33602, 1.48128, 1.55666
   -
      class: coarse_gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8282043865468577e+01,
          -1.6229134554996833e+01, -1.5143539193570851e+01,
          -1.4083013768402894e+01, -1.3525937975865240e+01,
          -1.3236124430747214e+01, -1.3029700997545882e+01,
          -1.2930426749147673e+01 ]
      ln_variance_std: [ 1.7900768432340985e-01, 2.3189475441837751e-01,
          2.3060148196799560e-01, 1.6411918522107355e-01,
          1.5034256978367913e-01, 1.7951629135871192e-01,
          2.0286036555168716e-01, 1.9526582192475184e-01 ]
      ln_variance_common_std: 1.0595020001879275e-01
      colour_mean: [ 3.1141956086906043e-02, -4.2228750839197887e-02 ]
      colour_std: [ 2.3375239575232644e-03, 1.8768410580458127e-03 ]
   # rough_paper: std (mm) per scale 0.167242, 0.372739, 0.513357, 0.681488, 0.780059, 0.833022, 0.887029, 0.934062
   -
      class: rough_paper
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7392135226710725e+01,
          -1.5789266854827416e+01, -1.5149079868776441e+01,
          -1.4582463918868870e+01, -1.4312280950799384e+01,
          -1.4180901482406306e+01, -1.4055266770571295e+01,
          -1.3951936251565117e+01 ]
      ln_variance_std: [ 1.5897464865939975e-01, 1.5721603989830421e-01,
          1.7370850671231325e-01, 1.7553917664847601e-01,
          1.9054123678717827e-01, 2.0107368907364956e-01,
          1.7865819931627017e-01, 1.6428347428194787e-01 ]
      ln_variance_common_std: 1.1139073724823521e-01
      colour_mean: [ 6.1616670898863510e-03, -1.9749538073206653e-02 ]
      colour_std: [ 2.5699278164242872e-03, 3.1163323922467900e-03 ]
