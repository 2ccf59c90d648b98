name: opt_uff2p07_seed1
kind: full
model: stance70
muscle_set: gait2392
delays:
  tau_fb: 0.04
  tau_trans: 0.04
posture:
  initial:
    lumbar_extension: -0.07601746571434347
    hip_flexion_r: -0.09357301510737603
    knee_angle_r: -0.05353888035200843
    ankle_angle_r: 0.08261316746751933
    hip_flexion_l: -0.09357301510737616
    knee_angle_l: -0.0535388803520087
    ankle_angle_l: 0.08261316746751968
  objective:
    lumbar_extension: -0.07601746571434347
    hip_flexion_r: -0.09357301510737603
    knee_angle_r: -0.05353888035200843
    ankle_angle_r: 0.08261316746751933
    hip_flexion_l: -0.09357301510737616
    knee_angle_l: -0.0535388803520087
    ankle_angle_l: 0.08261316746751968
u_ff:
  glut_med1: 0.11000825064235109
  glut_med2: 0.09083782472051392
  glut_med3: 0.11695788101637322
  bifemlh: 0.029324978708066267
  bifemsh: 0.011301157848072119
  sar: 0.019810680582634493
  add_mag2: 0.037648091693774005
  tfl: 0.04939307037407587
  pect: 0.12126983919810258
  grac: 0.01002664124985135
  glut_max1: 0.10172691550396212
  glut_max2: 0.11576724642552688
  glut_max3: 0.14766990108942485
  iliacus: 0.14384325561504374
  psoas: 0.13275278795264153
  quad_fem: 0.07809766514207002
  gem: 0.03834986611212905
  peri: 0.14063593213459846
  rect_fem: 0.08598869191099615
  vas_int: 0.5799869969154404
  med_gas: 0.017394962606916104
  lat_gas: 0.017231162256463373
  soleus: 0.11542625740415288
  tib_post: 0.053281414798004356
  flex_dig: 0.046286878206090606
  flex_hal: 0.05362138020967844
  tib_ant: 0.12672533054373192
  per_brev: 0.020053025219887978
  per_long: 0.03002838818333871
  per_tert: 0.1312272367324427
  ext_dig: 0.08721105189613926
  ext_hal: 0.09465297681128536
  ercspn: 0.13384535662873603
  intobl: 0.14307408400648028
  extobl: 0.14730235439277456
gains:
  kp_lumbar_ext: 4.684187610925645
  kd_lumbar_ext: 3.762658186334468
  kp_lumbar_flex: 0.0034466240478103326
  kd_lumbar_flex: 0.03598345912630216
  kp_hip_ext: 1.0886176763813598
  kd_hip_ext: 0.4418320174854907
  kp_hip_flex: 10.458071441199493
  kd_hip_flex: 0.11669207430970598
  kp_knee_ext: 0.6268124347786537
  kd_knee_ext: 0.24960050339343376
  kp_knee_flex: 111.99126999594785
  kd_knee_flex: 0.011156043272193631
  kp_ankle_ext: 75.77974017855621
  kd_ankle_ext: 0.045080308944797226
  kp_ankle_flex: 1.5873017191507544
  kd_ankle_flex: 3.1163608668173994
  kp_biarticular: 0.3824785980012157
  kd_biarticular: 2.1139034127416814
provenance:
  command: runs/sci/with_limits.py gains --out runs/sci/limits_uff_wide_w0.001 --targets
    2.07 --seed-scale 0.1 --sigma 0.5 --max-iter 150 --validate 60 --preset-dir runs/sci/presets
  seed: 1
  J: 1017968.7995525326
  T_fail: 1.647
  generations: 150
  evaluations: 3000
  stop:
    maxiter: '150'
  date: '2026-12-14T00:26:23+00:00'
  u_ff_norm_sum_squares: 1.2841715143209211
  u_ff_left_right_max_difference: 5.10702591327572e-15
  u_ff_target: 2.07
  P: 100.0
  D: 20.0
  parametrisation: log
  sigma0: 0.5
  seed_scale: 0.1
  episode_duration: 5.0
  u_ff_norm_reading: sum_squares
  validation_duration: 60.0
  validation_t_fail: 1.647
  validation_fail_reason: toe_r_off
  plant: 'stance70 plant + the .osim CoordinateLimitForces (KneeLimit_r/l, LumbarExtensionLimit
    of models/stance70.yaml limit_forces) applied as joint torques by an experiment
    wrapper; the project plant does not apply them (enabled: false)'
  objective_posture_stage: stance-optimize posture --w-omega 0.001 (CoM_x -0.0060
    m, BoS_x -0.0050 m)
  uff_search: stance-optimize uff --p-values 5 10 20 50 100 200 400 --d-values 0.5
    1 2 5 10 20 40 (3/49 stood 60 s)
  validation_top8_60s:
  - gen: 32
    idx: 4
    J5: 5.4352
    t_fail: 14.865
    reason: heel_r_off
  - gen: 34
    idx: 10
    J5: 5.5416
    t_fail: 10.945
    reason: heel_r_off
  - gen: 56
    idx: 14
    J5: 5.5708
    t_fail: 60.0
    reason: ''
  - gen: 56
    idx: 15
    J5: 5.6432
    t_fail: 60.0
    reason: ''
  - gen: 52
    idx: 5
    J5: 5.7663
    t_fail: 60.0
    reason: ''
  - gen: 56
    idx: 10
    J5: 5.7773
    t_fail: 60.0
    reason: ''
  - gen: 28
    idx: 17
    J5: 5.787
    t_fail: 60.0
    reason: ''
  - gen: 55
    idx: 1
    J5: 5.8033
    t_fail: 41.463
    reason: toe_r_off
