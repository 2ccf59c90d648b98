name: default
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
  glut_med1: 0.1895818416541402
  glut_med2: 0.15512913449022822
  glut_med3: 0.15112015475483234
  bifemlh: 0.0665930683959231
  bifemsh: 0.009035602094175896
  sar: 0.019322048627835143
  add_mag2: 0.12861299421202824
  tfl: 0.1169372799445173
  pect: 0.1684728886686294
  grac: 0.009866731786959829
  glut_max1: 0.15090312389671443
  glut_max2: 0.18960675576469196
  glut_max3: 0.2958048321021368
  iliacus: 0.1871038868169626
  psoas: 0.1836371416651622
  quad_fem: 0.10783152411482826
  gem: 0.07573954747991574
  peri: 0.13633393648447453
  rect_fem: 0.11559710650247616
  vas_int: 0.31272938818635776
  med_gas: 0.004693859413350689
  lat_gas: 0.0027731309093729168
  soleus: 0.10406807584632803
  tib_post: 0.033690858725849544
  flex_dig: 0.05801296319147092
  flex_hal: 0.04394947315992111
  tib_ant: 0.10788005908449042
  per_brev: 0.018110638578964767
  per_long: 0.03468750609818584
  per_tert: 0.13516412115875243
  ext_dig: 0.09324352664853275
  ext_hal: 0.08830575508600226
  ercspn: 0.27460441485321996
  intobl: 0.2772802070208415
  extobl: 0.2720091094629485
gains:
  kp_lumbar_ext: 3.323528738293414
  kd_lumbar_ext: 1.6288922451916301
  kp_lumbar_flex: 0.7837144940237447
  kd_lumbar_flex: 0.230003521756929
  kp_hip_ext: 7.775667249019811
  kd_hip_ext: 1.9747813830144767
  kp_hip_flex: 7.6510141610742055
  kd_hip_flex: 0.5912724225357245
  kp_knee_ext: 13.609536623922114
  kd_knee_ext: 2.572329197311274
  kp_knee_flex: 1.763418963715976
  kd_knee_flex: 0.32255768047834193
  kp_ankle_ext: 51.74596619111599
  kd_ankle_ext: 4.087714798036984
  kp_ankle_flex: 6.656616723282425
  kd_ankle_flex: 2.076508607339311
  kp_biarticular: 7.290696173504135
  kd_biarticular: 1.0538414095238036
provenance:
  command: stance-optimize joint --out runs/joint/fast --label l1p6 --seed-preset
    runs/joint/fast/presets120/opt_joint_hold1p8_seed1.yaml --hold-norm 1.6 --stages
    5 20 --stage-generations 15 5 --stage-sigmas 0.1 0.05 --validate-durations 60
    120 --validate-top 4 --preset-dir runs/joint/fast/presets120 --nthread 2
  seed: 1
  J: 56.05511403408556
  T_fail: 20.0
  generations: 5
  evaluations: 100
  stop:
    maxiter: '5'
  date: '2026-12-15T01:05:24+00:00'
  u_ff_norm_sum_squares: 1.6000000000000003
  u_ff_left_right_max_difference: 0.0
  design: joint u_ff + gains (stance_optimizer.joint_design)
  label: l1p6
  seed_preset: runs/joint/fast/presets120/opt_joint_hold1p8_seed1.yaml
  popsize: 20
  stages:
  - - 5.0
    - 15
    - 0.1
  - - 20.0
    - 5
    - 0.05
  uff_param: logit
  sigma_uff: 1.0
  w_effort: 0.0
  hold_norm: 1.6
  w_emg: 0.0
  validate:
  - 60.0
  - 120.0
  stage_wall_s:
  - 102.50133788000221
  - 71.52900184700047
  stage_holders:
  - 72
  - 26
  candidate:
    stage: 1
    generation: 1
    row: 0
    stage_duration: 20.0
  stage_j_stability: 1.119868728682191
  validation:
    '60':
      t_fail: 60.0
      fail_reason: ''
      j_stability: 3.2257805210094834
    '120':
      t_fail: 120.0
      fail_reason: ''
      j_stability: 6.4767054291448725
  emg:
    window: mean activation over the second half of the 120 s validation, right side
    muscles:
      biceps_femoris:
        activation: 0.061086126989120554
        deviation: null
      medial_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      lateral_gastrocnemius:
        activation: 0.009999999999993325
        deviation: null
      soleus:
        activation: 0.11576869044992419
        deviation: 0.06576869044992419
      tibialis_anterior:
        activation: 0.1079942744941745
        deviation: null
      erector_spinae:
        activation: 0.2644010266548989
        deviation: null
      rectus_abdominis_1:
        activation: 0.28050777719816256
        deviation: null
      rectus_abdominis_2:
        activation: 0.27497392606887294
        deviation: null
  plant: fast plant (commit 89cad4f), direct mode
  validation_240s: 'stood 240 s: stance-episode --preset <this file> --duration 240
    --json'
  lineage: "opt_uff3p44_seed1 (\u03A3c\xB2 3.48) \u2192 held \u03A3c\xB2 3.0 \u2192\
    \ 2.6 \u2192 2.3 \u2192 2.07 \u2192 1.8 (5-s stages, 15 generations each, run\
    \ labels hold3p0 \u2026 hold1p8) \u2192 1.6 (5 s \xD7 15 + 20 s \xD7 5, label\
    \ l1p6); run folder runs/joint/fast"
  sway_30_60s: CoM AP range 3.95 mm, CoP AP range 29.94 mm (direct mode, 120 s episode)
  J_stability_240s: 13.026
  copied_from: models/presets/opt_joint_l1p6_seed1.yaml
  selection: "joint u_ff + gains design: the most physiologically plausible stander\
    \ of the 120-s validations (fewest muscles outside the EMG ranges, then smallest\
    \ deviation, then smallest \u03A3c\xB2; only the soleus bound \u2264 0.05 is known:\
    \ soleus 0.116, the lowest of all 120-s standers). \u03A3c\xB2 1.60 < 3.48 (opt_uff3p44_seed1,\
    \ the lowest 60-s stander of the two-stage design) and it stands 120 s (and 240\
    \ s)"
