name: opt_robust_a_seed1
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
  kp_lumbar_ext: 4.136732639222848
  kd_lumbar_ext: 1.115478023857527
  kp_lumbar_flex: 1.0337196776189441
  kd_lumbar_flex: 0.7549116996343795
  kp_hip_ext: 12.889209546495337
  kd_hip_ext: 4.388112138837189
  kp_hip_flex: 4.468262358660566
  kd_hip_flex: 0.3152620637974801
  kp_knee_ext: 11.939158290277806
  kd_knee_ext: 0.6479356921552487
  kp_knee_flex: 7.268385691452742
  kd_knee_flex: 7.950692516688668
  kp_ankle_ext: 44.91095643030882
  kd_ankle_ext: 5.403991692708211
  kp_ankle_flex: 14.89935697927784
  kd_ankle_flex: 24.25428412084422
  kp_biarticular: 3.941807860575652
  kd_biarticular: 0.15740197369797942
integral:
  gains:
    ki_lumbar_ext: 0.5398100845969505
    ki_lumbar_flex: -0.37746189155670384
    ki_hip_ext: -0.8408278371392202
    ki_hip_flex: 0.13473749848498587
    ki_knee_ext: 0.18706278624196435
    ki_knee_flex: -0.31331470491938174
    ki_ankle_ext: 0.03776153310787661
    ki_ankle_flex: -0.9893898029478427
    ki_biarticular: 0.5529805384917369
  limit: 0.2
command_filter:
  tau: 0.0
provenance:
  design: robust ensemble design (stance_optimizer.robust_design)
  command: stance-optimize robust --seed-preset opt_uff4p00_seed1 --out bench/campaigns/robust_a
    --label a --popsize 10 --pathways integral command_filter --stages 8 20 30 --stage-generations
    15 8 4 --stage-sigmas 0.15 0.1 0.05 --stage-conditions corners corners nine --w-limit-cycle
    0.05 --validate-duration 60 --validate-set nine --validate-top 3 --nthread 2 --preset-dir
    models/presets --seed 1
  seed_preset: models/presets/opt_uff4p00_seed1.yaml
  seed: 1
  popsize: 10
  blocks:
  - - gains
    - 18
  - - integral
    - 9
  - - command_filter
    - 1
  aggregate: mean+worst
  w_limit_cycle: 0.05
  w_sway: 0.01
  noise:
    sensory_noise: 0.0
    sensory_velocity_noise: 0.0
    motor_noise: 0.0
    motor_noise_mode: additive
    noise_cutoff_hz: 0.0
    vestibular_noise: 0.0
    vestibular_rate_noise: 0.0
    visual_noise: 0.0
    visual_velocity_noise: 0.0
  stages:
  - duration: 8.0
    generations: 15
    sigma0: 0.15
    conditions:
    - F1.00_d0ms
    - F0.80_d0ms
    - F1.00_d20ms
    - F0.80_d20ms
    - F0.90_d10ms
  - duration: 20.0
    generations: 8
    sigma0: 0.1
    conditions:
    - F1.00_d0ms
    - F0.80_d0ms
    - F1.00_d20ms
    - F0.80_d20ms
    - F0.90_d10ms
  - duration: 30.0
    generations: 4
    sigma0: 0.05
    conditions:
    - F1.00_d0ms
    - F1.00_d10ms
    - F1.00_d20ms
    - F0.90_d0ms
    - F0.90_d10ms
    - F0.90_d20ms
    - F0.80_d0ms
    - F0.80_d10ms
    - F0.80_d20ms
  validate_duration: 60.0
  stage_wall_s:
  - 466.8158737390004
  - 493.03410546199984
  - 611.7389459739989
  date: '2026-12-21T14:37:53+00:00'
  J: 0.7186492187236647
  survival_cost: 0.6909537037037037
  limit_cycle_p2p_mm: 5.539103003992208
  sway_term: 0.0
  stage_J: 0.6123029943000113
  cells_stood: 4
  seed_J: 0.8184912254981523
  validation:
    F1.00_d0ms:
      strength: 1.0
      extra_delay_s: 0.0
      seed: null
      t_fail: 60.0
      fail_reason: ''
      sway:
        cop_p2p_mm: 5.539103003992208
        rms_mm: 1.6602280078895117
        range_mm: 5.539353597034533
        mvelo_mm_s: 0.2445545268386372
        mfreq_hz: 0.0720626725067263
        f95_hz: 0.0999666777740753
        low_frac: 0.9998541593964447
        range_ratio: 1.0193736166140668
    F1.00_d10ms:
      strength: 1.0
      extra_delay_s: 0.01
      seed: null
      t_fail: 60.0
      fail_reason: ''
      sway:
        cop_p2p_mm: 5.909039012348631
        rms_mm: 1.6587984303994308
        range_mm: 5.906209912016127
        mvelo_mm_s: 1.7690345336564
        mfreq_hz: 0.7474230702855245
        f95_hz: 2.2325891369543482
        low_frac: 0.6827621560680288
        range_ratio: 1.0951247409382578
    F1.00_d20ms:
      strength: 1.0
      extra_delay_s: 0.02
      seed: null
      t_fail: 20.529
      fail_reason: toe_r_off
      sway:
        cop_p2p_mm: null
        rms_mm: null
        range_mm: null
        mvelo_mm_s: null
        mfreq_hz: null
        f95_hz: null
        low_frac: null
        range_ratio: null
    F0.90_d0ms:
      strength: 0.9
      extra_delay_s: 0.0
      seed: null
      t_fail: 60.0
      fail_reason: ''
      sway:
        cop_p2p_mm: 10.069489786432303
        rms_mm: 2.5911203616313983
        range_mm: 10.069493190725069
        mvelo_mm_s: 0.567554859821003
        mfreq_hz: 0.11100374651828383
        f95_hz: 0.13328890369876706
        low_frac: 0.9999970380475725
        range_ratio: 1.0318702399336017
    F0.90_d10ms:
      strength: 0.9
      extra_delay_s: 0.01
      seed: null
      t_fail: 60.0
      fail_reason: ''
      sway:
        cop_p2p_mm: 27.208148777382313
        rms_mm: 7.507472069542037
        range_mm: 27.20828204137545
        mvelo_mm_s: 4.687884968106356
        mfreq_hz: 0.12183621274000969
        f95_hz: 0.13328890369876706
        low_frac: 0.9999993664101829
        range_ratio: 1.0605051916909294
    F0.90_d20ms:
      strength: 0.9
      extra_delay_s: 0.02
      seed: null
      t_fail: 24.905
      fail_reason: toe_r_off
      sway:
        cop_p2p_mm: null
        rms_mm: null
        range_mm: null
        mvelo_mm_s: null
        mfreq_hz: null
        f95_hz: null
        low_frac: null
        range_ratio: null
    F0.80_d0ms:
      strength: 0.8
      extra_delay_s: 0.0
      seed: null
      t_fail: 4.314
      fail_reason: heel_r_off
      sway:
        cop_p2p_mm: null
        rms_mm: null
        range_mm: null
        mvelo_mm_s: null
        mfreq_hz: null
        f95_hz: null
        low_frac: null
        range_ratio: null
    F0.80_d10ms:
      strength: 0.8
      extra_delay_s: 0.01
      seed: null
      t_fail: 4.112
      fail_reason: heel_r_off
      sway:
        cop_p2p_mm: null
        rms_mm: null
        range_mm: null
        mvelo_mm_s: null
        mfreq_hz: null
        f95_hz: null
        low_frac: null
        range_ratio: null
    F0.80_d20ms:
      strength: 0.8
      extra_delay_s: 0.02
      seed: null
      t_fail: 3.991
      fail_reason: heel_r_off
      sway:
        cop_p2p_mm: null
        rms_mm: null
        range_mm: null
        mvelo_mm_s: null
        mfreq_hz: null
        f95_hz: null
        low_frac: null
        range_ratio: null
