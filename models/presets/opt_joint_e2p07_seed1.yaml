name: opt_joint_e2p07_seed1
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
  glut_med1: 0.24693143466941667
  glut_med2: 0.14848960424223692
  glut_med3: 0.21212312040045475
  bifemlh: 0.066064639965586
  bifemsh: 0.0088078677263383
  sar: 0.01984602935603499
  add_mag2: 0.19064012120718535
  tfl: 0.166153020357385
  pect: 0.18304264521047015
  grac: 0.012502089729887577
  glut_max1: 0.1394095149134153
  glut_max2: 0.24763133481232422
  glut_max3: 0.3024033204640432
  iliacus: 0.2136340287074652
  psoas: 0.2317806171879252
  quad_fem: 0.11055514653261053
  gem: 0.07667693944372977
  peri: 0.21076341463399834
  rect_fem: 0.10797164701926559
  vas_int: 0.31596936601462056
  med_gas: 0.005779921879011471
  lat_gas: 0.004719850461195385
  soleus: 0.11863929541216545
  tib_post: 0.04952741472146557
  flex_dig: 0.06044426540426628
  flex_hal: 0.057290747750819285
  tib_ant: 0.12963708510663507
  per_brev: 0.016159337236533292
  per_long: 0.039303055577881434
  per_tert: 0.14520059211351255
  ext_dig: 0.09247796934155035
  ext_hal: 0.097505603842508
  ercspn: 0.29883409239372943
  intobl: 0.35612057617186005
  extobl: 0.24809486998465907
gains:
  kp_lumbar_ext: 3.4464231067457396
  kd_lumbar_ext: 1.609046428545749
  kp_lumbar_flex: 0.6263351173349407
  kd_lumbar_flex: 0.2678837215642279
  kp_hip_ext: 6.593955568769643
  kd_hip_ext: 1.475906896835717
  kp_hip_flex: 6.751275035783877
  kd_hip_flex: 0.5388338418523432
  kp_knee_ext: 13.19902534545516
  kd_knee_ext: 3.1019673816448603
  kp_knee_flex: 1.732709128766322
  kd_knee_flex: 0.3457610741409508
  kp_ankle_ext: 50.20380323866284
  kd_ankle_ext: 6.0769287693298
  kp_ankle_flex: 3.9347724693507344
  kd_ankle_flex: 2.1744398141481396
  kp_biarticular: 7.8001892215755
  kd_biarticular: 1.6870942446585302
provenance:
  command: stance-optimize joint --out runs/joint/fast --label e2p07 --seed-preset
    runs/joint/fast/presets/opt_joint_hold2p07_seed1.yaml --hold-norm 2.07 --w-emg
    1000 --stages 5 20 --stage-generations 20 5 --stage-sigmas 0.1 0.05 --validate-durations
    60 120 --validate-top 4 --preset-dir runs/joint/fast/presets120 --nthread 2
  seed: 1
  J: 59.16476439355437
  T_fail: 20.0
  generations: 5
  evaluations: 100
  stop:
    maxiter: '5'
  date: '2026-12-15T01:01:36+00:00'
  u_ff_norm_sum_squares: 2.0700000000000007
  u_ff_left_right_max_difference: 0.0
  design: joint u_ff + gains (stance_optimizer.joint_design)
  label: e2p07
  seed_preset: runs/joint/fast/presets/opt_joint_hold2p07_seed1.yaml
  popsize: 20
  stages:
  - - 5.0
    - 20
    - 0.1
  - - 20.0
    - 5
    - 0.05
  uff_param: logit
  sigma_uff: 1.0
  w_effort: 0.0
  hold_norm: 2.07
  w_emg: 1000.0
  validate:
  - 60.0
  - 120.0
  stage_wall_s:
  - 212.6084187740007
  - 101.51278811099928
  stage_holders:
  - 202
  - 21
  candidate:
    stage: 1
    generation: 3
    row: 5
    stage_duration: 20.0
  stage_j_stability: 1.0637614530635262
  validation:
    '60':
      t_fail: 60.0
      fail_reason: ''
      j_stability: 2.6517953772556986
    '120':
      t_fail: 120.0
      fail_reason: ''
      j_stability: 5.03321714315385
  emg:
    window: mean activation over the second half of the 120 s validation, right side
    muscles:
      biceps_femoris:
        activation: 0.06526602217806443
        deviation: null
      medial_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      lateral_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      soleus:
        activation: 0.12767504946962852
        deviation: 0.07767504946962851
      tibialis_anterior:
        activation: 0.1289482112223103
        deviation: null
      erector_spinae:
        activation: 0.2937081879037996
        deviation: null
      rectus_abdominis_1:
        activation: 0.35707035893139283
        deviation: null
      rectus_abdominis_2:
        activation: 0.24896834360576323
        deviation: null
  plant: fast plant (commit 89cad4f), direct mode
  validation_240s: 'stood 240 s: stance-episode --preset <this file> --duration 240
    --json'
  lineage: "opt_uff3p44_seed1 \u2192 held \u03A3c\xB2 3.0 \u2192 2.6 \u2192 2.3 \u2192\
    \ 2.07 (label hold2p07) \u2192 held 2.07 with the EMG term w_emg 1000 (5 s \xD7\
    \ 20 + 20 s \xD7 5, label e2p07); run folder runs/joint/fast"
  sway_30_60s: CoM AP range 0.06 mm, CoP AP range 0.07 mm (direct mode, 120 s episode)
  J_stability_240s: 9.796
