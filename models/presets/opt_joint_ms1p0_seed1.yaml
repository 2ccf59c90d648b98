name: opt_joint_ms1p0_seed1
kind: full
model: stance70
muscle_set: gait2392
delays:
  tau_fb: 0.04
  tau_trans: 0.04
posture:
  initial:
    lumbar_extension: -0.07975122753746934
    hip_flexion_r: -0.09006191213356247
    knee_angle_r: -0.021041628896509366
    ankle_angle_r: 0.10301568663788818
    hip_flexion_l: -0.09006191213356071
    knee_angle_l: -0.02104162889651246
    ankle_angle_l: 0.10301568663788988
  objective:
    lumbar_extension: -0.07975122753746934
    hip_flexion_r: -0.09006191213356247
    knee_angle_r: -0.021041628896509366
    ankle_angle_r: 0.10301568663788818
    hip_flexion_l: -0.09006191213356071
    knee_angle_l: -0.02104162889651246
    ankle_angle_l: 0.10301568663788988
u_ff:
  glut_med1: 0.14525754038156669
  glut_med2: 0.1456356965830857
  glut_med3: 0.08340542461853155
  bifemlh: 0.04057413061458886
  bifemsh: 0.009424915753062892
  sar: 0.015375907101989137
  add_mag2: 0.1321129418449094
  tfl: 0.10997963463289802
  pect: 0.1249371920368771
  grac: 0.009021386804524389
  glut_max1: 0.12950598197267363
  glut_max2: 0.14936121357257423
  glut_max3: 0.23071358583628548
  iliacus: 0.18083916810682743
  psoas: 0.16768308328379383
  quad_fem: 0.07720444851601603
  gem: 0.05768701936639393
  peri: 0.0689954894913985
  rect_fem: 0.07482651718507695
  vas_int: 0.2006335776419802
  med_gas: 0.003998705650866412
  lat_gas: 0.002260028843391118
  soleus: 0.0818743550718909
  tib_post: 0.020228885061592684
  flex_dig: 0.05741055787361578
  flex_hal: 0.031079136089207354
  tib_ant: 0.06498343279727199
  per_brev: 0.011330092290434244
  per_long: 0.025268156025634116
  per_tert: 0.07523945220673374
  ext_dig: 0.045895976854151706
  ext_hal: 0.05093157311804655
  ercspn: 0.22466969863743752
  intobl: 0.27912345989602866
  extobl: 0.18803743191663363
gains:
  kp_lumbar_ext: 2.826667581173011
  kd_lumbar_ext: 1.042238596845996
  kp_lumbar_flex: 0.6727239713204036
  kd_lumbar_flex: 0.26441500682122104
  kp_hip_ext: 5.421213521254535
  kd_hip_ext: 1.701596723863878
  kp_hip_flex: 4.107716887326614
  kd_hip_flex: 0.6383317949340387
  kp_knee_ext: 13.852570585856167
  kd_knee_ext: 1.2715224339016864
  kp_knee_flex: 1.9792434942081825
  kd_knee_flex: 0.34905053065047154
  kp_ankle_ext: 51.57575086223687
  kd_ankle_ext: 4.529658372160433
  kp_ankle_flex: 7.928871084899819
  kd_ankle_flex: 2.4382347271253164
  kp_biarticular: 6.3327937683792666
  kd_biarticular: 0.7854514247606735
vestibular:
  delay: 0.05
  gains:
    kp_lumbar_ext: 0.0
    kd_lumbar_ext: 0.0
    kp_lumbar_flex: 0.0
    kd_lumbar_flex: 0.0
    kp_hip_ext: 0.9794840306745572
    kd_hip_ext: 0.21954899645208278
    kp_hip_flex: -0.702108310299874
    kd_hip_flex: 0.144757165138901
    kp_knee_ext: 0.0
    kd_knee_ext: 0.0
    kp_knee_flex: 0.0
    kd_knee_flex: 0.0
    kp_ankle_ext: 1.6835200147702696
    kd_ankle_ext: 0.18081147601594016
    kp_ankle_flex: 1.8471618339651545
    kd_ankle_flex: 0.24847982219292591
    kp_biarticular: 0.0
    kd_biarticular: 0.0
  noise:
    pitch: 0.0
    pitch_rate: 0.0
visual:
  delay: 0.1
  gains:
    kp_lumbar_ext: 0.0
    kd_lumbar_ext: 0.0
    kp_lumbar_flex: 0.0
    kd_lumbar_flex: 0.0
    kp_hip_ext: -1.093204156672493
    kd_hip_ext: 0.026150980898828002
    kp_hip_flex: 1.0972320539042884
    kd_hip_flex: -0.07659719264267012
    kp_knee_ext: 0.0
    kd_knee_ext: 0.0
    kp_knee_flex: 0.0
    kd_knee_flex: 0.0
    kp_ankle_ext: -0.3529616625562805
    kd_ankle_ext: -0.08937091029112061
    kp_ankle_flex: 1.1057664835633934
    kd_ankle_flex: 0.06454604044546461
    kp_biarticular: 0.0
    kd_biarticular: 0.0
  noise:
    head_position: 0.0
    head_velocity: 0.0
provenance:
  command: stance-optimize joint --out runs/ms --label ms1p0 --seed-preset models/presets/opt_joint_l1p2_seed1.yaml
    --hold-norm 1.0 --stages 5 20 --stage-generations 15 30 --stage-sigmas 0.1 0.05
    --validate-durations 60 120 --validate-top 4 --preset-dir runs/ms/presets --nthread
    2 --seed 1 --channels vestibular visual --channel-groups ankle_ext ankle_flex
    hip_ext hip_flex
  seed: 1
  J: 49.2199745382295
  T_fail: 20.0
  generations: 30
  evaluations: 600
  stop:
    maxiter: '30'
  date: '2026-12-15T02:58:06+00:00'
  u_ff_norm_sum_squares: 1.0
  u_ff_left_right_max_difference: 0.0
  design: joint u_ff + gains (stance_optimizer.joint_design)
  label: ms1p0
  seed_preset: models/presets/opt_joint_l1p2_seed1.yaml
  popsize: 20
  stages:
  - - 5.0
    - 15
    - 0.1
  - - 20.0
    - 30
    - 0.05
  uff_param: logit
  sigma_uff: 1.0
  w_effort: 0.0
  hold_norm: 1.0
  w_emg: 0.0
  validate:
  - 60.0
  - 120.0
  channels:
  - vestibular
  - visual
  channel_groups:
  - ankle_ext
  - ankle_flex
  - hip_ext
  - hip_flex
  channel_fields:
    vestibular_delay: 0.05
    vestibular_noise: 0.0
    vestibular_rate_noise: 0.0
    visual_delay: 0.1
    visual_noise: 0.0
    visual_velocity_noise: 0.0
  stage_wall_s:
  - 46.40664450100303
  - 410.12662595899565
  stage_holders:
  - 24
  - 313
  candidate:
    stage: 1
    generation: 13
    row: 9
    stage_duration: 20.0
  stage_j_stability: 0.9826868243547111
  validation:
    '60':
      t_fail: 60.0
      fail_reason: ''
      j_stability: 2.7668259075592574
    '120':
      t_fail: 120.0
      fail_reason: ''
      j_stability: 5.443047337484909
  emg:
    window: mean activation over the second half of the 120 s validation, right side
    muscles:
      biceps_femoris:
        activation: 0.03476873213869268
        deviation: null
      medial_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      lateral_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      soleus:
        activation: 0.08516516045619037
        deviation: 0.035165160456190364
      tibialis_anterior:
        activation: 0.009999999999993325
        deviation: null
      erector_spinae:
        activation: 0.22086389604447615
        deviation: null
      rectus_abdominis_1:
        activation: 0.2800470842992074
        deviation: null
      rectus_abdominis_2:
        activation: 0.18888703867208026
        deviation: null
