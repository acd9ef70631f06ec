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
      temperature: 3.4822710196951077e+00
      signatures: 1666
      held_out_accuracy: 9.1416566626650664e-01
      held_out: condition
      unknown_mean_z2: 1.1877957839287163e+01
      confidence_logistic: [ -3.2002202739400082e-01,
          6.2896235522142352e-01, -9.8300637509832256e-01 ]
   -
      distance: gaussian
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 5.0700524856321740e+00
      signatures: 1666
      held_out_accuracy: 9.5618247298919568e-01
      held_out: condition
      unknown_mean_z2: 1.4783842674122866e+01
      confidence_logistic: [ -5.5184801556646059e+00,
          2.1950861531005215e+00, -1.9255292117557183e+00 ]
   -
      distance: z
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 1.8301090571035510e+00
      signatures: 1666
      held_out_accuracy: 9.0756302521008403e-01
      held_out: condition
      unknown_mean_z2: 1.1877957839287163e+01
      confidence_logistic: [ 4.2748152767037556e-01,
          4.4175992095248789e-01, -1.2033594195046191e+00 ]
   -
      distance: z
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 2.5828038441548102e+00
      signatures: 1666
      held_out_accuracy: 9.5258103241296521e-01
      held_out: condition
      unknown_mean_z2: 1.4783842674122866e+01
      confidence_logistic: [ -1.5332481687882380e+00,
          1.2222808833242103e+00, -1.9020292709756648e+00 ]
   -
      distance: euclidean
      colour: 0
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 4.4196076377066962e-01
      signatures: 1666
      held_out_accuracy: 9.2557022809123646e-01
      held_out: condition
      unknown_mean_z2: 5.7009320381555490e+01
      confidence_logistic: [ 9.0520330115423686e-01,
          1.1326705744605388e+00, -8.7640196547649851e-01 ]
   -
      distance: euclidean
      colour: 1
      colour_weight: 3.
      min_log_spread: 5.0000000000000003e-02
      temperature: 4.3714886443995454e-01
      signatures: 1666
      held_out_accuracy: 9.3277310924369750e-01
      held_out: condition
      unknown_mean_z2: 4.2028464188807888e+01
      confidence_logistic: [ 6.8767135262610857e-01,
          1.2143908423455370e+00, -1.0266755343059173e+00 ]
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
   # smooth: std (mm) per scale 0.1, 0.1, 0.1, 0.100001, 0.102062, 0.110059, 0.127939, 0.142802
   -
      class: smooth
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8420680743952310e+01,
          -1.8420680743952310e+01, -1.8420680743952310e+01,
          -1.8420668295840038e+01, -1.8379863492044983e+01,
          -1.8228984176616017e+01, -1.7927910550996252e+01,
          -1.7708097070076565e+01 ]
      ln_variance_std: [ 9.6471510103847538e-02, 9.6471510103847538e-02,
          9.6471510103847538e-02, 9.6447355558000908e-02,
          7.3356710459798830e-02, 1.2969582808548866e-01,
          2.6429723055998744e-01, 3.2091753574716136e-01 ]
      ln_variance_common_std: 1.0545884957058617e-01
      colour_mean: [ 1.5214259199669100e-01, -2.2683966692037905e-01 ]
      colour_std: [ 5.8271188561912074e-03, 5.5800104841894392e-03 ]
   # dirt: std (mm) per scale 0.231722, 0.393932, 0.52225, 0.740392, 0.931026, 1.07654, 1.29588, 1.49668
   -
      class: dirt
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.6739947996566364e+01,
          -1.5678663037798783e+01, -1.5114729444939346e+01,
          -1.4416660939755122e+01, -1.3958447241016975e+01,
          -1.3668000550280654e+01, -1.3297132944507450e+01,
          -1.3009013877464096e+01 ]
      ln_variance_std: [ 8.5044884729916126e-01, 5.8515252672346751e-01,
          4.7604522205067284e-01, 3.8124140752473107e-01,
          3.2945737766331062e-01, 3.2384068007199285e-01,
          3.1884306656436173e-01, 3.7026000554991823e-01 ]
      ln_variance_common_std: 3.9549063169912513e-01
      colour_mean: [ 1.9108660872475156e-01, -2.3538322170394932e-01 ]
      colour_std: [ 7.2307339749079552e-03, 4.8762695101221276e-03 ]
   # grass: std (mm) per scale 11.6936, 19.7851, 21.8031, 25.7559, 28.6799, 28.9477, 30.0028, 30.5561
   -
      class: grass
      runs: 0
      signatures: 226
      ln_variance_mean: [ -8.8974302474936966e+00,
          -7.8456510286036387e+00, -7.6514099450229187e+00,
          -7.3181863113418570e+00, -7.1031197417241003e+00,
          -7.0845273248144904e+00, -7.0129278866586118e+00,
          -6.9763803122659667e+00 ]
      ln_variance_std: [ 4.9795946567640420e-01, 3.5330366983059258e-01,
          2.9216531753693581e-01, 2.1555478853138255e-01,
          1.1749005721128876e-01, 8.8927298748478031e-02,
          1.1079480398997020e-01, 1.1968526724918718e-01 ]
      ln_variance_common_std: 2.3135684641539406e-01
      colour_mean: [ -1.6545769459145268e-01, -3.1341371650167926e-01 ]
      colour_std: [ 1.6568101908545199e-01, 1.8452443494164669e-01 ]
   # mulch: std (mm) per scale 8.62129, 11.1084, 12.1215, 12.9801, 13.4166, 13.6305, 13.8602, 14.3538
   -
      class: mulch
      runs: 0
      signatures: 240
      ln_variance_mean: [ -9.5070414102316985e+00,
          -9.0001101754788717e+00, -8.8255414175659848e+00,
          -8.6886784490789370e+00, -8.6225230251219411e+00,
          -8.5908860143919306e+00, -8.5574704021093382e+00,
          -8.4874761662637219e+00 ]
      ln_variance_std: [ 2.6893706946362889e-01, 3.1273318070496586e-01,
          3.3395091501479740e-01, 3.6463572210285716e-01,
          3.9727625409263706e-01, 3.9932856088045654e-01,
          4.0549662511100626e-01, 3.9488753309067331e-01 ]
      ln_variance_common_std: 3.6711181987777813e-01
      colour_mean: [ 2.6037461439288057e-01, -3.4383657237358539e-01 ]
      colour_std: [ 1.6686855450319896e-02, 1.6970285829616762e-02 ]
   # gravel: std (mm) per scale 0.519321, 0.841041, 1.01167, 1.15472, 1.23081, 1.27759, 1.3242, 1.37453
   -
      class: gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.5125977997920677e+01,
          -1.4161739266921055e+01, -1.3792301307258272e+01,
          -1.3527786968430114e+01, -1.3400172638672784e+01,
          -1.3325558325602161e+01, -1.3253892680346221e+01,
          -1.3179289971856019e+01 ]
      ln_variance_std: [ 7.2406821429102874e-01, 5.5603475387020640e-01,
          4.4015820448746928e-01, 3.9289540394086925e-01,
          3.6450951294898853e-01, 3.6601742020430023e-01,
          3.8153212487587607e-01, 3.5760910936153922e-01 ]
      ln_variance_common_std: 5.6243488486967963e-01
      colour_mean: [ 3.0306026795134281e-02, -3.9578289403103997e-02 ]
      colour_std: [ 5.6157920030785501e-03, 7.8434984790292789e-03 ]
   # coarse_gravel: std (mm) per scale 0.10821, 0.301961, 0.517045, 0.879003, 1.16103, 1.34108, 1.49095, 1.56656
   -
      class: coarse_gravel
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.8262880938661684e+01,
          -1.6210425847889866e+01, -1.5134761343826730e+01,
          -1.4073444759449949e+01, -1.3516887931808416e+01,
          -1.3228558867392987e+01, -1.3016684834057546e+01,
          -1.2917744241212763e+01 ]
      ln_variance_std: [ 2.0289755775345875e-01, 2.5107308672027839e-01,
          2.4319391521118222e-01, 1.6832707692991108e-01,
          1.5107197752667659e-01, 1.8139465293906601e-01,
          2.0734987282640771e-01, 2.0048871963748341e-01 ]
      ln_variance_common_std: 1.0192258282731548e-01
      colour_mean: [ 3.1143069162377773e-02, -4.2227890993766559e-02 ]
      colour_std: [ 2.3349142859967454e-03, 1.8791568208676558e-03 ]
   # rough_paper: std (mm) per scale 0.167766, 0.373632, 0.514816, 0.684756, 0.784311, 0.837892, 0.891904, 0.937406
   -
      class: rough_paper
      runs: 0
      signatures: 240
      ln_variance_mean: [ -1.7385877070642056e+01,
          -1.5784480144923737e+01, -1.5143401977293916e+01,
          -1.4572896265081924e+01, -1.4301409441744664e+01,
          -1.4169243658275906e+01, -1.4044304206226649e+01,
          -1.3944788784624375e+01 ]
      ln_variance_std: [ 1.5082939274908602e-01, 1.5989611180031604e-01,
          1.7344382070001962e-01, 1.7349996999590850e-01,
          1.8810909563190883e-01, 1.9706272916697590e-01,
          1.7557706029927470e-01, 1.6104530592683389e-01 ]
      ln_variance_common_std: 1.0469370820831500e-01
      colour_mean: [ 6.1641409801988321e-03, -1.9748663854316725e-02 ]
      colour_std: [ 2.5686339626503625e-03, 3.1190265907509135e-03 ]
