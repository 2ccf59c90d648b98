name: opt_joint_ms0p6_seed1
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
  glut_med1: 0.06742344131050063
  glut_med2: 0.11213847971339716
  glut_med3: 0.0416677876576434
  bifemlh: 0.03808945691832377
  bifemsh: 0.00843908918099644
  sar: 0.009166590933439555
  add_mag2: 0.09832482135151452
  tfl: 0.0932800029615462
  pect: 0.11735816956537391
  grac: 0.00497223244622456
  glut_max1: 0.12098922244881018
  glut_max2: 0.09713304168110606
  glut_max3: 0.15905395900548538
  iliacus: 0.14257295489059096
  psoas: 0.12123069487500801
  quad_fem: 0.08384575511009079
  gem: 0.03920785232043175
  peri: 0.06757198076116809
  rect_fem: 0.043024489650694525
  vas_int: 0.1749902949602815
  med_gas: 0.003485493175798734
  lat_gas: 0.0018687886252436833
  soleus: 0.08472194285296178
  tib_post: 0.01957799283055281
  flex_dig: 0.04424460283763395
  flex_hal: 0.03459354789119972
  tib_ant: 0.05653294420570264
  per_brev: 0.009112865985446354
  per_long: 0.02331679848112897
  per_tert: 0.06409126844816468
  ext_dig: 0.030096966159431235
  ext_hal: 0.03384319066760417
  ercspn: 0.15772233889944806
  intobl: 0.2407816136866228
  extobl: 0.11749083270783041
gains:
  kp_lumbar_ext: 2.0782740773219066
  kd_lumbar_ext: 0.9699089676357726
  kp_lumbar_flex: 0.6026222664625255
  kd_lumbar_flex: 0.2798758685225263
  kp_hip_ext: 5.73375727315906
  kd_hip_ext: 1.2430807159645092
  kp_hip_flex: 5.887164662235407
  kd_hip_flex: 0.5753843243091051
  kp_knee_ext: 16.486414567144703
  kd_knee_ext: 1.4261023136120392
  kp_knee_flex: 1.2978213229153748
  kd_knee_flex: 0.2486210263455064
  kp_ankle_ext: 50.37312620014172
  kd_ankle_ext: 4.262313907285239
  kp_ankle_flex: 7.487206989138843
  kd_ankle_flex: 2.268339799899875
  kp_biarticular: 3.3588439305116693
  kd_biarticular: 0.4723037738409062
vestibular:
  delay: 0.05
  gains:
    kp_lumbar_ext: 0.0
    kd_lumbar_ext: 0.0
    kp_lumbar_flex: 0.0
    kd_lumbar_flex: 0.0
    kp_hip_ext: -2.394882033837568
    kd_hip_ext: -0.04157501060289907
    kp_hip_flex: -1.6372922564541197
    kd_hip_flex: -0.0507155945441187
    kp_knee_ext: 0.0
    kd_knee_ext: 0.0
    kp_knee_flex: 0.0
    kd_knee_flex: 0.0
    kp_ankle_ext: 1.682646639743981
    kd_ankle_ext: 0.09097328571369348
    kp_ankle_flex: 3.846217912619328
    kd_ankle_flex: 0.034923881451050964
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
    kp_hip_ext: -2.5766058510383183
    kd_hip_ext: -0.02704335158697494
    kp_hip_flex: -1.378261992921619
    kd_hip_flex: -0.2089729141099214
    kp_knee_ext: 0.0
    kd_knee_ext: 0.0
    kp_knee_flex: 0.0
    kd_knee_flex: 0.0
    kp_ankle_ext: 1.1003789546932214
    kd_ankle_ext: -0.031793809317546884
    kp_ankle_flex: 2.2386670618379414
    kd_ankle_flex: -0.31162073531952034
    kp_biarticular: 0.0
    kd_biarticular: 0.0
  noise:
    head_position: 0.0
    head_velocity: 0.0
provenance:
  command: stance-optimize joint --out runs/ms --label ms0p6 --seed-preset runs/ms/presets/opt_joint_ms0p8_seed1.yaml
    --hold-norm 0.6 --stages 5 20 --stage-generations 15 30 --stage-sigmas 0.1 0.05
    --validate-durations 60 120 --validate-top 4 --preset-dir runs/ms/presets --nthread
    2 --seed 1 --channels vestibular visual --channel-groups ankle_ext ankle_flex
    hip_ext hip_flex
  seed: 1
  J: 82.92682312471347
  T_fail: 20.0
  generations: 30
  evaluations: 600
  stop:
    maxiter: '30'
  date: '2026-12-15T03:15:12+00:00'
  u_ff_norm_sum_squares: 0.6000000000000003
  u_ff_left_right_max_difference: 0.0
  design: joint u_ff + gains (stance_optimizer.joint_design)
  label: ms0p6
  seed_preset: runs/ms/presets/opt_joint_ms0p8_seed1.yaml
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
  hold_norm: 0.6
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
  - 46.94026057499832
  - 166.70628552699964
  stage_holders:
  - 12
  - 37
  candidate:
    stage: 1
    generation: 14
    row: 15
    stage_duration: 20.0
  stage_j_stability: 1.6577063117977726
  validation:
    '60':
      t_fail: 60.0
      fail_reason: ''
      j_stability: 4.401822086556685
    '120':
      t_fail: 120.0
      fail_reason: ''
      j_stability: 8.515967930616128
  emg:
    window: mean activation over the second half of the 120 s validation, right side
    muscles:
      biceps_femoris:
        activation: 0.03181602562916385
        deviation: null
      medial_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      lateral_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      soleus:
        activation: 0.0867644572100194
        deviation: 0.03676445721001939
      tibialis_anterior:
        activation: 0.009999999999993325
        deviation: null
      erector_spinae:
        activation: 0.16511919974991382
        deviation: null
      rectus_abdominis_1:
        activation: 0.2385830426360972
        deviation: null
      rectus_abdominis_2:
        activation: 0.11545282114960008
        deviation: null
