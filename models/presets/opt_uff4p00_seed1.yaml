name: opt_uff4p00_seed1
kind: full
model: stance70
muscle_set: gait2392
delays:
  tau_fb: 0.04
  tau_trans: 0.04
posture:
  initial:
    lumbar_extension: -0.07876478927504199
    hip_flexion_r: -0.08414230898104635
    knee_angle_r: -0.01920595504012827
    ankle_angle_r: 0.1091535468095541
    hip_flexion_l: -0.08414230898104476
    knee_angle_l: -0.019205955040134354
    ankle_angle_l: 0.10915354680955681
  objective:
    lumbar_extension: -0.07876478927504199
    hip_flexion_r: -0.08414230898104635
    knee_angle_r: -0.01920595504012827
    ankle_angle_r: 0.1091535468095541
    hip_flexion_l: -0.08414230898104476
    knee_angle_l: -0.019205955040134354
    ankle_angle_l: 0.10915354680955681
u_ff:
  glut_med1: 0.3190733317176315
  glut_med2: 0.27875473646214105
  glut_med3: 0.34559852271049224
  bifemlh: 0.1079342553793591
  bifemsh: 0.026062515739677532
  sar: 0.04184024586877137
  add_mag2: 0.11916365660860047
  tfl: 0.11128478735234054
  pect: 0.24149231698813756
  grac: 0.013687195791327551
  glut_max1: 0.3113025335861043
  glut_max2: 0.34799764816181394
  glut_max3: 0.40502461348209823
  iliacus: 0.31053268096587433
  psoas: 0.2968629573801528
  quad_fem: 0.1684932232213775
  gem: 0.09435470260625686
  peri: 0.37086698869321677
  rect_fem: 0.12486472932356016
  vas_int: 0.5350024886116767
  med_gas: 0.013225438192544492
  lat_gas: 0.01274361992877707
  soleus: 0.1650725504848532
  tib_post: 0.10202023981188471
  flex_dig: 0.09174101328377443
  flex_hal: 0.09900046909685013
  tib_ant: 0.1965029994943061
  per_brev: 0.024065181312875293
  per_long: 0.0517004665699233
  per_tert: 0.19368254261938056
  ext_dig: 0.14725517121383608
  ext_hal: 0.15424885208313455
  ercspn: 0.3457332940057974
  intobl: 0.33576152718561786
  extobl: 0.3462403093436871
gains:
  kp_lumbar_ext: 4.8114510497109535
  kd_lumbar_ext: 1.0847274287807278
  kp_lumbar_flex: 1.2496395711259636
  kd_lumbar_flex: 0.9020262421815839
  kp_hip_ext: 16.700241049920486
  kd_hip_ext: 5.889061914189583
  kp_hip_flex: 5.969838200927316
  kd_hip_flex: 0.2912330046879594
  kp_knee_ext: 12.639760271122258
  kd_knee_ext: 0.7568895606982917
  kp_knee_flex: 7.44971052253464
  kd_knee_flex: 8.397863436476829
  kp_ankle_ext: 43.35685194395336
  kd_ankle_ext: 3.335474385290963
  kp_ankle_flex: 16.656305483238288
  kd_ankle_flex: 21.23008338046617
  kp_biarticular: 4.72291533773629
  kd_biarticular: 0.21273463758654665
provenance:
  command: stance-optimize gains --out runs/fine/uff_ridge
    --targets 4.00 --seed 1 --param log --sigma 0.5 --seed-scale 0.1 --max-iter 40
    --duration 5 --validate 60 --preset-dir runs/fine/presets
  seed: 1
  J: 9.024436016899196
  T_fail: 5.0
  generations: 40
  evaluations: 800
  stop:
    maxiter: '40'
  date: '2026-12-14T01:50:52+00:00'
  u_ff_norm_sum_squares: 3.9492112612955936
  u_ff_left_right_max_difference: 1.149080830487037e-14
  u_ff_target: 4.0
  P: 140.0
  D: 30.0
  parametrisation: log
  sigma0: 0.5
  seed_scale: 0.1
  episode_duration: 5.0
  u_ff_norm_reading: sum_squares
  validation_duration: 60.0
  validation_t_fail: 60.0
  validation_fail_reason: ''
