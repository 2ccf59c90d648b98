name: opt_joint_ms0p2_seed1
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
  glut_med1: 0.016067210820640283
  glut_med2: 0.0681993568933456
  glut_med3: 0.032227197184782154
  bifemlh: 0.011895724683871563
  bifemsh: 0.0031319316158560802
  sar: 0.002612962406116915
  add_mag2: 0.0428553502156313
  tfl: 0.04837682136363844
  pect: 0.07313008761822964
  grac: 0.0015555256897339697
  glut_max1: 0.06936824465231362
  glut_max2: 0.045957060486716134
  glut_max3: 0.06036251177605517
  iliacus: 0.1282928954051664
  psoas: 0.04576535505778965
  quad_fem: 0.039698168543671974
  gem: 0.021630536399093632
  peri: 0.03942024589855438
  rect_fem: 0.020738050459719524
  vas_int: 0.14779243438818382
  med_gas: 0.0019696375286053247
  lat_gas: 0.0007892436965032068
  soleus: 0.07048815558763377
  tib_post: 0.015297681593333029
  flex_dig: 0.026842228281474253
  flex_hal: 0.016918252396667298
  tib_ant: 0.05688895767994368
  per_brev: 0.0067596431666351285
  per_long: 0.02027418291132188
  per_tert: 0.02550518448747651
  ext_dig: 0.009393396104362963
  ext_hal: 0.014985071332981256
  ercspn: 0.06982965233606256
  intobl: 0.07997887370825138
  extobl: 0.08504104219217835
gains:
  kp_lumbar_ext: 1.462808895127192
  kd_lumbar_ext: 0.8608287663911693
  kp_lumbar_flex: 0.7549691858706249
  kd_lumbar_flex: 0.15043810772921512
  kp_hip_ext: 5.829299224375898
  kd_hip_ext: 1.1094294519933063
  kp_hip_flex: 3.8792581234748673
  kd_hip_flex: 0.5845207013198185
  kp_knee_ext: 18.534761100961664
  kd_knee_ext: 1.2345330834066128
  kp_knee_flex: 1.7433397487819948
  kd_knee_flex: 0.15485540369108433
  kp_ankle_ext: 21.921436231681803
  kd_ankle_ext: 3.0617597060359327
  kp_ankle_flex: 5.8517422471680245
  kd_ankle_flex: 3.3643220978932487
  kp_biarticular: 2.0428557375387912
  kd_biarticular: 0.25441138135530106
vestibular:
  delay: 0.05
  gains:
    kp_lumbar_ext: 0.0
    kd_lumbar_ext: 0.0
    kp_lumbar_flex: 0.0
    kd_lumbar_flex: 0.0
    kp_hip_ext: -0.6626931381652654
    kd_hip_ext: 0.08830893856469003
    kp_hip_flex: -3.325912623821276
    kd_hip_flex: -0.0898234592182928
    kp_knee_ext: 0.0
    kd_knee_ext: 0.0
    kp_knee_flex: 0.0
    kd_knee_flex: 0.0
    kp_ankle_ext: 1.8248957448447558
    kd_ankle_ext: -0.07873048417816986
    kp_ankle_flex: 1.2639094778366142
    kd_ankle_flex: -0.003162096450096241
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
    kp_hip_ext: -3.729951252944549
    kd_hip_ext: -0.026080373409196493
    kp_hip_flex: -2.712346405297556
    kd_hip_flex: -0.1275411179847868
    kp_knee_ext: 0.0
    kd_knee_ext: 0.0
    kp_knee_flex: 0.0
    kd_knee_flex: 0.0
    kp_ankle_ext: -0.45124260208295236
    kd_ankle_ext: 0.28699145357326983
    kp_ankle_flex: 1.6514192482922039
    kd_ankle_flex: 0.015789062709012563
    kp_biarticular: 0.0
    kd_biarticular: 0.0
  noise:
    head_position: 0.0
    head_velocity: 0.0
provenance:
  command: stance-optimize joint --out runs/ms --label ms0p2 --seed-preset runs/ms/presets/opt_joint_ms0p3_seed1.yaml
    --hold-norm 0.2 --stages 5 20 --stage-generations 15 30 --stage-sigmas 0.1 0.05
    --validate-durations 60 120 --validate-top 4 --preset-dir runs/ms/presets --nthread
    2 --seed 1 --channels vestibular visual --channel-groups ankle_ext ankle_flex
    hip_ext hip_flex
  seed: 1
  J: 108.86259985761762
  T_fail: 20.0
  generations: 30
  evaluations: 600
  stop:
    maxiter: '30'
  date: '2026-12-15T03:45:04+00:00'
  u_ff_norm_sum_squares: 0.20000000000000007
  u_ff_left_right_max_difference: 0.0
  design: joint u_ff + gains (stance_optimizer.joint_design)
  label: ms0p2
  seed_preset: runs/ms/presets/opt_joint_ms0p3_seed1.yaml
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
  hold_norm: 0.2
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
  - 30.468583316003787
  - 124.58143040200048
  stage_holders:
  - 6
  - 49
  candidate:
    stage: 1
    generation: 21
    row: 15
    stage_duration: 20.0
  stage_j_stability: 2.171360625037782
  validation:
    '60':
      t_fail: 60.0
      fail_reason: ''
      j_stability: 6.3218872281665535
    '120':
      t_fail: 120.0
      fail_reason: ''
      j_stability: 12.501857815917006
  emg:
    window: mean activation over the second half of the 120 s validation, right side
    muscles:
      biceps_femoris:
        activation: 0.012244893436539409
        deviation: null
      medial_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      lateral_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      soleus:
        activation: 0.10625490811991199
        deviation: 0.05625490811991199
      tibialis_anterior:
        activation: 0.040564984053332316
        deviation: null
      erector_spinae:
        activation: 0.07622137405522895
        deviation: null
      rectus_abdominis_1:
        activation: 0.0792474977274434
        deviation: null
      rectus_abdominis_2:
        activation: 0.08435192485843306
        deviation: null
