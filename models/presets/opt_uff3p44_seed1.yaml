name: opt_uff3p44_seed1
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
  glut_med1: 0.2900529093072977
  glut_med2: 0.24429113418660572
  glut_med3: 0.3062980290858036
  bifemlh: 0.0954709636988855
  bifemsh: 0.018011402943232446
  sar: 0.041877411641079096
  add_mag2: 0.09989678480514932
  tfl: 0.10771743510637
  pect: 0.24527161181974166
  grac: 0.011946083804530582
  glut_max1: 0.27023276303121163
  glut_max2: 0.3039144227292959
  glut_max3: 0.37197226908633596
  iliacus: 0.30755652282696855
  psoas: 0.29203453182166195
  quad_fem: 0.17210618775218145
  gem: 0.09364333021910756
  peri: 0.346666864866933
  rect_fem: 0.1237241771501407
  vas_int: 0.5415601253165928
  med_gas: 0.010392452435179894
  lat_gas: 0.01030237003453119
  soleus: 0.11285014831607318
  tib_post: 0.07407262278389078
  flex_dig: 0.06736642032852633
  flex_hal: 0.07109085576489846
  tib_ant: 0.18522984900717365
  per_brev: 0.01766022699840901
  per_long: 0.037023029384843344
  per_tert: 0.18615395503308302
  ext_dig: 0.1342238668593299
  ext_hal: 0.142481850343537
  ercspn: 0.31900130509133917
  intobl: 0.327130631987658
  extobl: 0.33641705828416807
gains:
  kp_lumbar_ext: 4.955619998730794
  kd_lumbar_ext: 2.097636505679424
  kp_lumbar_flex: 0.928564857260092
  kd_lumbar_flex: 0.26495908656624245
  kp_hip_ext: 9.589460648045074
  kd_hip_ext: 2.728185927809222
  kp_hip_flex: 9.16198255336258
  kd_hip_flex: 0.5849665016570404
  kp_knee_ext: 7.649046464684314
  kd_knee_ext: 3.7500714487494013
  kp_knee_flex: 2.4032244612112925
  kd_knee_flex: 0.470447297244165
  kp_ankle_ext: 36.860669508382706
  kd_ankle_ext: 15.153877383622486
  kp_ankle_flex: 5.071136181608077
  kd_ankle_flex: 1.261189434522646
  kp_biarticular: 8.575115112064482
  kd_biarticular: 1.087146855975776
provenance:
  command: stance-optimize gains --out runs/fine/uff_ridge
    --targets 3.44 --seed 1 --param log --sigma 0.5 --seed-scale 0.1 --max-iter 40
    --duration 5 --validate 60 --preset-dir runs/fine/presets
  seed: 1
  J: 17.95171777097969
  T_fail: 5.0
  generations: 40
  evaluations: 800
  stop:
    maxiter: '40'
  date: '2026-12-14T01:36:54+00:00'
  u_ff_norm_sum_squares: 3.4808766281225867
  u_ff_left_right_max_difference: 9.547918011776346e-15
  u_ff_target: 3.44
  P: 100.0
  D: 30.0
  parametrisation: log
  sigma0: 0.5
  seed_scale: 0.1
  episode_duration: 5.0
  u_ff_norm_reading: sum_squares
  validation_duration: 60.0
  validation_t_fail: 60.0
  validation_fail_reason: ''
