name: opt_uff6p00_seed1_g56c15
kind: full
model: stance70
muscle_set: gait2392
delays:
  tau_fb: 0.04
  tau_trans: 0.04
posture:
  initial:
    lumbar_extension: -0.08208400000067133
    hip_flexion_r: -0.08438365754226368
    knee_angle_r: -0.024925935934287796
    ankle_angle_r: 0.10119471480584
    hip_flexion_l: -0.08438365754226636
    knee_angle_l: -0.02492593593428395
    ankle_angle_l: 0.1011947148058367
  objective:
    lumbar_extension: -0.08208400000067133
    hip_flexion_r: -0.08438365754226368
    knee_angle_r: -0.024925935934287796
    ankle_angle_r: 0.10119471480584
    hip_flexion_l: -0.08438365754226636
    knee_angle_l: -0.02492593593428395
    ankle_angle_l: 0.1011947148058367
u_ff:
  glut_med1: 0.4476637329497912
  glut_med2: 0.43211575964965543
  glut_med3: 0.46237669759232314
  bifemlh: 0.17703198266417908
  bifemsh: 0.022673207190563725
  sar: 0.056112267471444835
  add_mag2: 0.2132536841599872
  tfl: 0.1656009076376287
  pect: 0.2991631159806547
  grac: 0.013825121110410088
  glut_max1: 0.4515849421178163
  glut_max2: 0.4652358386592738
  glut_max3: 0.48279089980020357
  iliacus: 0.40374562153350346
  psoas: 0.3944551286616917
  quad_fem: 0.21593908248609675
  gem: 0.1329655657216053
  peri: 0.4637133420023171
  rect_fem: 0.17799168495760942
  vas_int: 0.6363534788877241
  med_gas: 0.011921096412563573
  lat_gas: 0.011221669851213222
  soleus: 0.16905806782194568
  tib_post: 0.11560975410561532
  flex_dig: 0.1050845643991177
  flex_hal: 0.11097830457601213
  tib_ant: 0.2539137903302445
  per_brev: 0.023578689626190193
  per_long: 0.057054322300190446
  per_tert: 0.25162610086431214
  ext_dig: 0.19065985467309915
  ext_hal: 0.1998163374146732
  ercspn: 0.44980491927303773
  intobl: 0.44004039453552574
  extobl: 0.4473919902031537
gains:
  kp_lumbar_ext: 4.196514148539089
  kd_lumbar_ext: 0.7792280548239447
  kp_lumbar_flex: 3.5506905959053707
  kd_lumbar_flex: 0.943297395290887
  kp_hip_ext: 14.991314476237969
  kd_hip_ext: 0.4649277042062476
  kp_hip_flex: 10.464361889228456
  kd_hip_flex: 3.71100445627964
  kp_knee_ext: 66.46459882861214
  kd_knee_ext: 1.5862173577153063
  kp_knee_flex: 14.683559102679787
  kd_knee_flex: 2.2543064747676262
  kp_ankle_ext: 8.552321794543642
  kd_ankle_ext: 3.044579684608051
  kp_ankle_flex: 72.87291338366241
  kd_ankle_flex: 11.741362978453944
  kp_biarticular: 1.9928832546300665
  kd_biarticular: 0.9480879909584656
provenance:
  command: runs/sci/with_limits.py gains --out runs/sci/limits_uff_wide_w0.001 --targets
    6.00 --seed-scale 0.1 --sigma 0.5 --max-iter 56 --validate 0 --preset-dir runs/sci/presets
    --resume
  seed: 1
  J: 5.643225883646498
  T_fail: 5.0
  generations: 56
  evaluations: 1120
  stop:
    maxiter: '56'
  date: '2026-12-14T00:41:41+00:00'
  u_ff_norm_sum_squares: 6.712228688336904
  u_ff_left_right_max_difference: 4.9682480351975755e-14
  u_ff_target: 6.0
  P: 200.0
  D: 40.0
  parametrisation: log
  sigma0: 0.5
  seed_scale: 0.1
  episode_duration: 5.0
  u_ff_norm_reading: sum_squares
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
  selection: lowest 60-s J_stability among the 60-s standers of the 8 lowest-J 5-s
    holders
  generation: 56
  candidate: 15
  validation_duration: 60.0
  validation_t_fail: 60.0
  validation_fail_reason: stood
  validation_project_plant:
    duration: 60.0
    t_fail: 60.0
    reason: stood
    J_stability: 1.794
    CoM_AP_range_30_60s_mm: 8.7
    CoP_AP_range_30_60s_mm: 12.0
    command: python runs/sci/eval_preset.py models/presets/default.yaml 60 (initial
      activation = u_ff, initial posture = preset initial)
  validation_limits_plant:
    duration: 60.0
    t_fail: 60.0
    J_stability: 1.303
    CoM_AP_range_30_60s_mm: 5.3
    CoP_AP_range_30_60s_mm: 7.1
