name: opt_joint_l1p2_seed1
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
  glut_med1: 0.16471594480660343
  glut_med2: 0.13604205532673327
  glut_med3: 0.1074691165477494
  bifemlh: 0.05136309340863404
  bifemsh: 0.011196660127067583
  sar: 0.017326880533372443
  add_mag2: 0.12804337713057873
  tfl: 0.12124928824272693
  pect: 0.16271255128648066
  grac: 0.009372832131736598
  glut_max1: 0.13405109887650524
  glut_max2: 0.15226100959787991
  glut_max3: 0.23522269718909733
  iliacus: 0.18619224061790496
  psoas: 0.16733182188344825
  quad_fem: 0.08960212186462568
  gem: 0.07299745999251896
  peri: 0.08311891751030813
  rect_fem: 0.09978454082857584
  vas_int: 0.2498670364138406
  med_gas: 0.004601424610288768
  lat_gas: 0.0028245390368144057
  soleus: 0.07532388435688295
  tib_post: 0.02385428914056647
  flex_dig: 0.06100732659763459
  flex_hal: 0.03741459292810767
  tib_ant: 0.09907875394865477
  per_brev: 0.015958413866770656
  per_long: 0.02706243354206385
  per_tert: 0.10375032834370951
  ext_dig: 0.062317975640214594
  ext_hal: 0.06718648080911029
  ercspn: 0.24941259661029547
  intobl: 0.2838793986749498
  extobl: 0.21477500172669928
gains:
  kp_lumbar_ext: 3.137570994621027
  kd_lumbar_ext: 1.2437342543852294
  kp_lumbar_flex: 0.7824131697977783
  kd_lumbar_flex: 0.2194718389983578
  kp_hip_ext: 6.660133626420762
  kd_hip_ext: 2.1292705692875606
  kp_hip_flex: 6.2919165762622615
  kd_hip_flex: 0.5650758038207364
  kp_knee_ext: 13.27262895090613
  kd_knee_ext: 1.6460197691026897
  kp_knee_flex: 2.0444508477746064
  kd_knee_flex: 0.30483855138667726
  kp_ankle_ext: 56.60214883063359
  kd_ankle_ext: 5.966294775319634
  kp_ankle_flex: 6.1104620619968255
  kd_ankle_flex: 2.7435033559066833
  kp_biarticular: 5.258439855561316
  kd_biarticular: 0.8958441187866254
provenance:
  command: stance-optimize joint --out runs/joint/fast --label l1p2 --seed-preset
    runs/joint/fast/presets120/opt_joint_l1p4_seed1.yaml --hold-norm 1.2
    --stages 5 20 --stage-generations 15 30 --stage-sigmas 0.1 0.05 --validate-durations
    60 120 --validate-top 4 --preset-dir runs/joint/fast/presets120 --nthread
    2 --wall-budget 10 --resume
  seed: 1
  J: 121.06009286887631
  T_fail: 20.0
  generations: 30
  evaluations: 600
  stop:
    maxiter: '30'
  date: '2026-12-15T01:21:54+00:00'
  u_ff_norm_sum_squares: 1.2
  u_ff_left_right_max_difference: 0.0
  design: joint u_ff + gains (stance_optimizer.joint_design)
  label: l1p2
  seed_preset: runs/joint/fast/presets120/opt_joint_l1p4_seed1.yaml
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
  hold_norm: 1.2
  w_emg: 0.0
  validate:
  - 60.0
  - 120.0
  stage_wall_s:
  - 74.73367958500148
  - 210.91542905400092
  stage_holders:
  - 18
  - 8
  candidate:
    stage: 1
    generation: 20
    row: 2
    stage_duration: 20.0
  stage_j_stability: 2.4207072228950643
  validation:
    '60':
      t_fail: 60.0
      fail_reason: ''
      j_stability: 8.448979356429797
    '120':
      t_fail: 120.0
      fail_reason: ''
      j_stability: 17.520211637154116
  emg:
    window: mean activation over the second half of the 120 s validation, right side
    muscles:
      biceps_femoris:
        activation: 0.07157872275012564
        deviation: null
      medial_gastrocnemius:
        activation: 0.010737393015565226
        deviation: null
      lateral_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      soleus:
        activation: 0.18818635397643446
        deviation: 0.13818635397643447
      tibialis_anterior:
        activation: 0.08718279766028007
        deviation: null
      erector_spinae:
        activation: 0.29324645819138995
        deviation: null
      rectus_abdominis_1:
        activation: 0.27252944296027404
        deviation: null
      rectus_abdominis_2:
        activation: 0.20407160084161266
        deviation: null
