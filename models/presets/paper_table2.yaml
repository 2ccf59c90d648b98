# Controller preset (schema: models/presets/SCHEMA.md). Gains-only: the paper does not publish u_ff.
name: paper_table2
kind: gains_only
model: stance70
muscle_set: gait2392
delays:
  tau_fb: 0.04
  tau_trans: 0.04
posture:
  initial:
    lumbar_extension: -0.20943951023931956
    hip_flexion_r: -0.10471975511965978
    knee_angle_r: -0.017453292519943295
    ankle_angle_r: 0.03490658503988659
    hip_flexion_l: -0.10471975511965978
    knee_angle_l: -0.017453292519943295
    ankle_angle_l: 0.03490658503988659
  objective:
    lumbar_extension: -0.20943951023931956
    hip_flexion_r: -0.10471975511965978
    knee_angle_r: -0.017453292519943295
    ankle_angle_r: 0.03490658503988659
    hip_flexion_l: -0.10471975511965978
    knee_angle_l: -0.017453292519943295
    ankle_angle_l: 0.03490658503988659
gains:
  kp_lumbar_ext: 0.05
  kd_lumbar_ext: 0.077
  kp_lumbar_flex: 0.02
  kd_lumbar_flex: 0.007
  kp_hip_ext: 0.05
  kd_hip_ext: 0.003
  kp_hip_flex: 0.131
  kd_hip_flex: 0.001
  kp_knee_ext: 0.046
  kd_knee_ext: 0.246
  kp_knee_flex: 0.108
  kd_knee_flex: 0.027
  kp_ankle_ext: 0.289
  kd_ankle_ext: 0.056
  kp_ankle_flex: 0.057
  kd_ankle_flex: 0.112
  kp_biarticular: 0.149
  kd_biarticular: 0.023
provenance:
  source: Jiang P, Chiba R, Takakusaki K, Ota J (2016) Generation of the Human Biped
    Stance by a Neural Controller Able to Compensate Neurological Time Delay. PLoS
    ONE
  gains: Table 2, row ||u_ff|| = 2.07 (the row the paper finds closest to human EMG,
    Table 3)
  posture: Table 1 objective posture (deg, q_OpenSim = -q_paper), used by the paper
    as initial and objective posture of the u_ff search; the posture of the gain optimisation
    (updated per u_ff) is not published
  u_ff: 'not published (the paper gives only ||u_ff||); kind gains_only: run the u_ff
    search before use'
  incomplete:
  - u_ff
  - gain-optimisation posture
