# Human quiet-standing reference values used by the stance_eval report.
# A verbatim subset (same ids, quotes and sources) of the project's reference compilation
# human_quiet_standing.yaml; every number was read in the source named by `found_in`, and
# `quote` holds the phrase it came from. null = looked for and not found.
meta:
  title: Human quiet-standing reference values (EMG, sway, joint coordination, CoM-CoP, ankle stiffness,
    perturbation)
  compiled_on: '2026-12-13'
  compiled_from: 'Stored public sources only: the Jiang 2016 paper text in this repository, the `search`
    tool''s pages corpus (study abstracts as held by third-party pages), and notebooks in the public GitHub
    repository demotu/datasets (BMClab balance data sets). There was no live internet access.'
  provenance_levels:
    primary_abstract: The number is in the study's own abstract, read from a third-party copy (PubMed
      mirror, publisher page, indexer).
    dataset_author_notebook: The number was printed by the data-set authors' own analysis notebook (a
      cell's output), in a public repository.
    secondary_quote: The number is quoted by another paper (mostly Jiang 2016). The original paper was
      not retrieved.
    not_found: Looked for and not found in the stored sources. The value is null.
  confidence_levels:
    high: Verbatim from the primary source's abstract or the data authors' output. The population and
      condition are clear.
    medium: Verbatim but secondary, or the definition or condition differs from what the evaluator needs
      (e.g. resultant instead of AP).
    low: Qualitative statement only, or the population or condition doesn't match quiet bipedal stance
      of young adults.
  global_caveats:
  - Sway magnitudes depend on trial length, sampling and filtering, stance width and foot position. Compare
    like with like before turning a mean +- SD into a pass/fail band.
  - 'Jiang 2016 compares simulated activations (0-1) directly with the Panzer 1995 %MVC ranges. Jiang
    notes: "The comparison was also affected by the EMG data normalization method employed by Panzer et
    al. [71]."'
  - The Jiang model is ~70 kg, 7 sagittal joints. Most of the human data below come from young adults
    but not matched for height or mass.
  selection: Subset (entries the stance_eval report uses, ids unchanged) of the project reference human_quiet_standing.yaml.
metrics:
- id: warnica2014_cop_ap_range
  name: CoP anterior-posterior displacement range during quiet stance
  category: sway
  direction: AP
  value:
    mean: 20.48
    sd: 6.97
  units: mm
  statistic: mean +- SD across subjects of (max - min) AP displacement
  n_subjects: 16
  population: young adults, age 22.6 (1.4) y, height 173.3 (11.1) cm, mass 70.7 (12.9) kg (mean (SD))
  condition: quiet stance (trial duration and stance details not given in Jiang 2016)
  source:
    citation: Warnica MJ, Weaver TB, Prentice SD, Laing AC. The influence of ankle muscle activation on
      postural sway during quiet stance. Gait & Posture. 2014;39(4):1115-1121.
    doi: 10.1016/j.gaitpost.2014.01.019
  found_in: shared/reference/paper/jiang2016-biped-stance-neural-controller.txt (Results, 'Evaluation
    of simulated results')
  quote: We compared the ranges with those reported by Warnica et al. [74], who reported the mean \pm
    SD of CoP AP and CoM AP to be 20.48 \pm 6.97 mm and 17.36 \pm 5 mm, respectively.
  provenance: secondary_quote
  confidence: medium
  note: Matches the brief. The Warnica paper itself isn't in the stored sources, so the value is confirmed
    only as quoted by Jiang. Jiang computed the simulated range as max - min over 30-60 s of a 60-s run.
    The trial length Warnica used for the human range is unknown here, and a range grows with trial length.
- id: warnica2014_com_ap_range
  name: CoM anterior-posterior displacement range during quiet stance
  category: sway
  direction: AP
  value:
    mean: 17.36
    sd: 5
  units: mm
  statistic: mean +- SD across subjects of (max - min) AP displacement
  n_subjects: 16
  population: young adults, age 22.6 (1.4) y, height 173.3 (11.1) cm, mass 70.7 (12.9) kg (mean (SD))
  condition: quiet stance
  source:
    citation: Warnica MJ, Weaver TB, Prentice SD, Laing AC (2014) Gait & Posture 39(4):1115-1121
    doi: 10.1016/j.gaitpost.2014.01.019
  found_in: shared/reference/paper/jiang2016-biped-stance-neural-controller.txt (Results)
  quote: who reported the mean \pm SD of CoP AP and CoM AP to be 20.48 \pm 6.97 mm and 17.36 \pm 5 mm,
    respectively.
  provenance: secondary_quote
  confidence: medium
  note: The SD is printed as "5" (no decimals) in Jiang 2016. Subject details are from Jiang's Methods
    ("16 young adults (whose age, height, and body mass (mean (SD)) were 22.6(1.4) years, 173.3(11.1)
    cm, and 70.7(12.9) kg").
- id: gunther2009_hip_knee_correlation
  name: Hip-knee angle correlation coefficient in quiet stance
  category: joint_coordination
  joints:
  - hip
  - knee
  value:
    mean: 0.89
    sd: 0.053
  units: dimensionless (correlation coefficient)
  statistic: mean +- SD (as quoted)
  n_subjects: null
  population: not stated in Jiang 2016
  condition: quiet human stance
  source:
    citation: Günther M, Grimmer S, Siebert T, Blickhan R (2009) J Biomech 42(16):2739-2746
    doi: 10.1016/j.jbiomech.2009.08.014
  found_in: shared/reference/paper/jiang2016-biped-stance-neural-controller.txt (Results)
  quote: which differs from the experimental data that hip and knee exhibit a positive correlation (0.89
    \pm 0.053) [43]
  provenance: secondary_quote
  confidence: medium
  note: Matches the brief.
- id: gunther2009_hip_ankle_correlation
  name: Hip-ankle angle correlation coefficient in quiet stance
  category: joint_coordination
  joints:
  - hip
  - ankle
  value:
    mean: -0.91
    sd: 0.054
  units: dimensionless (correlation coefficient)
  statistic: mean +- SD (as quoted)
  n_subjects: null
  population: not stated in Jiang 2016
  condition: quiet human stance
  source:
    citation: 'Günther M, Grimmer S, Siebert T, Blickhan R. All leg joints contribute to quiet human stance:
      A mechanical analysis. J Biomech. 2009;42(16):2739-2746.'
    doi: 10.1016/j.jbiomech.2009.08.014
  found_in: shared/reference/paper/jiang2016-biped-stance-neural-controller.txt (Results)
  quote: This result fits the experimental data that hip and ankle angle are negatively correlated (-0.91
    \pm 0.054)
  provenance: secondary_quote
  confidence: medium
  note: Matches the brief. The original wasn't retrieved, so the sign convention for joint angles is unknown;
    check it before comparing signs.
- id: gunther2009_knee_ankle_correlation
  name: Knee-ankle angle correlation coefficient in quiet stance (two modes observed)
  category: joint_coordination
  joints:
  - knee
  - ankle
  value:
    in_phase:
      mean: 0.88
      sd: 0.0
    anti_phase:
      mean: -0.87
      sd: 0.054
  units: dimensionless (correlation coefficient)
  statistic: mean +- SD (as quoted). Both modes were observed across subjects or trials
  n_subjects: null
  population: not stated in Jiang 2016
  condition: quiet human stance
  source:
    citation: Günther M, Grimmer S, Siebert T, Blickhan R (2009) J Biomech 42(16):2739-2746
    doi: 10.1016/j.jbiomech.2009.08.014
  found_in: shared/reference/paper/jiang2016-biped-stance-neural-controller.txt (Results)
  quote: Both in-phase (0.88 \pm 0.000) and anti-phase (-0.87 \pm 0.054) of correlations between ankle
    and knee were observed [43].
  provenance: secondary_quote
  confidence: medium
  note: Matches the brief (0.88 / -0.87). The SD of the in-phase mode is printed as 0.000 in Jiang 2016,
    which may be a typo or a single value; treat it as unknown. A test should accept either sign for knee-ankle.
- id: bds2016_cop_mean_speed_young_eo_firm
  name: CoP mean speed (resultant path length / duration), young adults, eyes open, firm surface
  category: sway
  direction: resultant (AP+ML)
  value:
    mean: 0.87
    sd: 0.301
  units: cm/s
  statistic: mean +- SD across subjects (each subject = median of 3 trials)
  n_subjects: 87
  population: 'young group of the BDS data set: 56 F + 31 M; age mean (SD) 27.8 (8.1) y F, 27.7 (7.3)
    y M. Not screened for health: the notebook''s young disability/illness counts are no/no 47, no/yes
    36, yes/no 1, yes/yes 3'
  condition: bipedal quiet standing 60 s, eyes open, rigid ("Firm") surface, force plate at 100 Hz, whole
    trial used
  source:
    citation: Santos DA, Duarte M. A public data set of human balance evaluations. PeerJ. 2016;4:e2648.
      (Values printed by the BDS companion notebook.)
    doi: 10.7717/peerj.2648
  found_in: github:demotu/datasets BDS/notebooks/BalanceDatasetAnalysis.ipynb @80fe4880d5e777f481a217355104ba72a5abb4eb
    (cell computing groupby AgeGroup/Vision/Surface mean, std)
  quote: Open   Firm      2.492   2.149   0.870  0.301    0.234  0.079
  quote_context: printed row of the AgeGroup=Young block. Columns are COParea mean, std | COPvelo mean,
    std | COPmfreq mean, std
  provenance: dataset_author_notebook
  confidence: medium
  note: 'The notebook code computes the speed as `np.sum(np.abs(np.sqrt(np.sum(np.diff(COP, axis=0)**2,
    axis=1))), axis=0)/(COP.shape[0]/freq)` with COP in cm. It is a planar (AP+ML) speed, not AP-only,
    so it is an upper bound on AP mean velocity. Subject counts are from the same notebook: "Of the 163
    subjects (87 young adults and 76 elderly adults)".'
- id: bds2016_cop_area_young_eo_firm
  name: CoP 95% prediction-ellipse area, young adults, eyes open, firm surface
  category: sway
  direction: planar
  value:
    mean: 2.492
    sd: 2.149
  units: cm^2
  statistic: mean +- SD across subjects (each subject = median of 3 trials)
  n_subjects: 87
  population: young group of the BDS data set (see bds2016_cop_mean_speed_young_eo_firm)
  condition: 60 s quiet standing, eyes open, firm surface
  source:
    citation: Santos DA, Duarte M (2016) PeerJ 4:e2648
    doi: 10.7717/peerj.2648
  found_in: github:demotu/datasets BDS/notebooks/BalanceDatasetAnalysis.ipynb @80fe4880d5e777f481a217355104ba72a5abb4eb
  quote: Open   Firm      2.492   2.149   0.870  0.301    0.234  0.079
  quote_context: printed row of the AgeGroup=Young block. Columns are COParea mean, std | COPvelo mean,
    std | COPmfreq mean, std
  provenance: dataset_author_notebook
  confidence: medium
  note: Area from `hyperellipsoid(COP)`, whose default is pvalue=.95 (prediction ellipse), in cm^2 (axis
    label 'COP area (cm$^2$)').
- id: bds2016_cop_mean_frequency_young_eo_firm
  name: CoP mean frequency (power-weighted AP/ML combination), young adults, eyes open, firm surface
  category: sway
  direction: resultant (power-weighted AP and ML)
  value:
    mean: 0.234
    sd: 0.079
  units: Hz
  statistic: mean +- SD across subjects (each subject = median of 3 trials)
  n_subjects: 87
  population: young group of the BDS data set
  condition: 60 s quiet standing, eyes open, firm surface. Welch PSD, Hanning window, nperseg=N/2
  source:
    citation: Santos DA, Duarte M (2016) PeerJ 4:e2648
    doi: 10.7717/peerj.2648
  found_in: github:demotu/datasets BDS/notebooks/BalanceDatasetAnalysis.ipynb @80fe4880d5e777f481a217355104ba72a5abb4eb
  quote: Open   Firm      2.492   2.149   0.870  0.301    0.234  0.079
  quote_context: 'printed row of the AgeGroup=Young block (last two columns = COPmfreq mean, std). Definition
    in the notebook: mf_res = (mf_ap*np.sum(P_ap) + mf_ml*np.sum(P_ml))/(np.sum(P_ap)+np.sum(P_ml))'
  provenance: dataset_author_notebook
  confidence: medium
  note: Not an AP-only mean power frequency. The AP-only value (Prieto 1996 style) was not found.
- id: pds_cop_mean_speed_young_eo_rigid
  name: CoP mean speed (resultant), young adults, eyes open, rigid surface (PDS data set)
  category: sway
  direction: resultant (AP+ML)
  value:
    mean: 0.9
    sd: 0.13
  units: cm/s
  statistic: mean +- SD across subjects (each subject = median of 3 trials)
  n_subjects: 27
  population: 'young group: 12 F + 15 M; age mean 28.08 y (range 21.83-37.92); mean height 1.71 m; mean
    mass 70.32 kg. Young disability/illness counts: no/no 16, no/yes 10, yes/no 1'
  condition: 60 s quiet standing (6000 samples at 100 Hz), eyes open, rigid surface, dual force plates
    (net COP)
  source:
    citation: 'PDS: A data set with kinematic and ground reaction forces of human balance (BMClab, M.
      Duarte). Data at Figshare DOI 10.6084/m9.figshare.4525082. Values printed by the PDS companion notebook.'
    doi: 10.6084/m9.figshare.4525082
  found_in: 'github:demotu/datasets PDS/notebooks/PostureDataset.ipynb @80fe4880d5e777f481a217355104ba72a5abb4eb
    (cell: PDSinfoCOP.groupby([AgeGroup, Vision, Surface]) mean, std)'
  quote: Rigid      2.55   1.24    0.90  0.13     0.19  0.05
  quote_context: printed row of the AgeGroup=Young, Vision=Open block. Columns are COParea mean, std |
    COPvelo mean, std | COPmfreq mean, std
  provenance: dataset_author_notebook
  confidence: medium
  note: Same definitions as the BDS entries (planar speed from net COP in cm, 100 Hz). An independent
    sample from the same lab. It agrees with BDS (0.87 cm/s).
- id: pds_cop_area_young_eo_rigid
  name: CoP 95% prediction-ellipse area, young adults, eyes open, rigid surface (PDS)
  category: sway
  direction: planar
  value:
    mean: 2.55
    sd: 1.24
  units: cm^2
  statistic: mean +- SD across subjects
  n_subjects: 27
  population: young group of PDS (see pds_cop_mean_speed_young_eo_rigid)
  condition: 60 s quiet standing, eyes open, rigid surface
  source:
    citation: PDS data set (BMClab), Figshare 10.6084/m9.figshare.4525082
    doi: 10.6084/m9.figshare.4525082
  found_in: github:demotu/datasets PDS/notebooks/PostureDataset.ipynb @80fe4880d5e777f481a217355104ba72a5abb4eb
  quote: Rigid      2.55   1.24    0.90  0.13     0.19  0.05
  quote_context: printed row of the AgeGroup=Young, Vision=Open block. Columns are COParea mean, std |
    COPvelo mean, std | COPmfreq mean, std
  provenance: dataset_author_notebook
  confidence: medium
  note: null
- id: pds_cop_mean_frequency_young_eo_rigid
  name: CoP mean frequency (power-weighted AP/ML), young adults, eyes open, rigid surface (PDS)
  category: sway
  direction: resultant (power-weighted AP and ML)
  value:
    mean: 0.19
    sd: 0.05
  units: Hz
  statistic: mean +- SD across subjects
  n_subjects: 27
  population: young group of PDS
  condition: 60 s quiet standing, eyes open, rigid surface
  source:
    citation: PDS data set (BMClab), Figshare 10.6084/m9.figshare.4525082
    doi: 10.6084/m9.figshare.4525082
  found_in: github:demotu/datasets PDS/notebooks/PostureDataset.ipynb @80fe4880d5e777f481a217355104ba72a5abb4eb
  quote: Rigid      2.55   1.24    0.90  0.13     0.19  0.05
  quote_context: printed row of the AgeGroup=Young, Vision=Open block. Columns are COParea mean, std |
    COPvelo mean, std | COPmfreq mean, std
  provenance: dataset_author_notebook
  confidence: medium
  note: null
- id: panzer1995_study_description
  name: Panzer 1995 EMG study design, as described by Jiang 2016
  category: emg
  value:
    n_young: 12
    young_age_years:
      min: 21
      max: 57
      mean: 38.4
    n_elderly: 12
    elderly_age_years:
      min: 63
      max: 77
      mean: 68.1
    n_muscles_recorded: 8
  units: counts and years
  statistic: study metadata (no EMG values)
  n_subjects: 24
  population: 12 young (age 21-57 y, mean 38.4) + 12 elderly (age 63-77 y, mean 68.1) normal subjects
  condition: erect posture on a platform, freely chosen foot position. EMG normalised to MVC, eight muscles
  source:
    citation: Panzer VP, Bandinelli S, Hallett M. Biomechanical assessment of quiet standing and changes
      associated with aging. Arch Phys Med Rehabil. 1995;76(2):151-157.
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: shared/reference/paper/jiang2016-biped-stance-neural-controller.txt (Methods, 'Evaluation
    of simulated results')
  quote: 'Experimental muscle activation range and mode value data were reported by Panzer et al. [71],
    who studied 24 normal subjects, including 12 young subjects (age: 21–57 years; mean age: 38.4 years)
    and 12 elderly subjects (age: 63–77 years; mean age: 68.1 years). In that study, the subjects stood
    in an erect posture on a platform with a freely chosen foot position. Electromyographic (EMG) data
    normalized by the maximal voluntary contraction (MVC) of eight muscles were collected.'
  provenance: secondary_quote
  confidence: medium
  note: 'Jiang''s Table 3 names the eight muscles: biceps femoris, medial gastrocnemius, lateral gastrocnemius,
    soleus, tibialis anterior, erector spinae, rectus abdominus 1 and rectus abdominus 2. Jiang reports
    its deviations from the range on the 0-1 activation scale (e.g. 0.025), so it used the ranges as fractions
    of MVC. The "young" group spans 21-57 years, so it isn''t a young-adult group in the usual sense.
    Jiang''s Fig 5 plots the ranges and modes, but the stored text holds no numbers for them.'
- id: panzer1995_emg_biceps_femoris
  name: Biceps femoris EMG during quiet standing (range and mode)
  category: emg
  muscle: biceps_femoris
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: null
  quote: null
  provenance: not_found
  confidence: none
  note: not found in stored sources (the paper is not stored; Jiang 2016 gives the values only as a figure,
    Fig 5)
- id: panzer1995_emg_medial_gastrocnemius
  name: Medial gastrocnemius EMG during quiet standing (range and mode)
  category: emg
  muscle: medial_gastrocnemius
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: null
  quote: null
  provenance: not_found
  confidence: none
  note: not found in stored sources
- id: panzer1995_emg_lateral_gastrocnemius
  name: Lateral gastrocnemius EMG during quiet standing (range and mode)
  category: emg
  muscle: lateral_gastrocnemius
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: null
  quote: null
  provenance: not_found
  confidence: none
  note: not found in stored sources
- id: panzer1995_emg_soleus
  name: Soleus EMG during quiet standing (range and mode)
  category: emg
  muscle: soleus
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: null
  quote: null
  provenance: not_found
  confidence: none
  note: not found in stored sources
- id: panzer1995_emg_tibialis_anterior
  name: Tibialis anterior EMG during quiet standing (range and mode)
  category: emg
  muscle: tibialis_anterior
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: null
  quote: null
  provenance: not_found
  confidence: none
  note: not found in stored sources
- id: panzer1995_emg_erector_spinae
  name: Erector spinae EMG during quiet standing (range and mode)
  category: emg
  muscle: erector_spinae
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: null
  quote: null
  provenance: not_found
  confidence: none
  note: not found in stored sources
- id: panzer1995_emg_rectus_abdominis_1
  name: Rectus abdominis (site 1) EMG during quiet standing (range and mode)
  category: emg
  muscle: rectus_abdominis_1
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: null
  quote: null
  provenance: not_found
  confidence: none
  note: not found in stored sources
- id: panzer1995_emg_rectus_abdominis_2
  name: Rectus abdominis (site 2) EMG during quiet standing (range and mode)
  category: emg
  muscle: rectus_abdominis_2
  value:
    min: null
    max: null
    mode: null
  units: fraction of MVC (as used by Jiang 2016)
  statistic: range (min-max) and mode over subjects
  n_subjects: 24
  population: see panzer1995_study_description
  condition: quiet standing
  source:
    citation: Panzer VP, Bandinelli S, Hallett M (1995) Arch Phys Med Rehabil 76(2):151-157
    doi: 10.1016/S0003-9993(95)80024-7
  found_in: shared/reference/paper/jiang2016-biped-stance-neural-controller.txt (Results, Table 3)
  quote: Only the result for rectus abdominus 2 was slightly higher (0.025) than the higher limit of the
    experimental data range.
  provenance: not_found
  confidence: none
  note: 'not found in stored sources. The only related fact: Jiang''s simulated RA2 activation at ||u_ff||
    = 2.07 was 0.025 above Panzer''s upper limit. The simulated value itself isn''t given in the text,
    so the limit can''t be recovered from it.'
- id: okada_fujiwara_soleus_natural_stance
  name: Soleus EMG in upright stance within the natural balance area
  category: emg
  muscle: soleus
  value:
    upper_bound: 5
  units: '% of MVC ("% max")'
  statistic: upper bound stated in the abstract (no mean or SD given for natural stance)
  n_subjects: 10
  population: male students
  condition: upright stance, feet closed and parallel. CFP held at set sagittal positions for 20 s each
  source:
    citation: Okada M, Fujiwara K. Relation between sagittal distribution of the foot pressure in upright
      stance and relative electromyograph magnitude in some leg and foot muscles. Journal of Human Ergology
      13(2):97-106 (year not shown in the retrieved record).
    doi: null
  found_in: https://eurekamag.com/research/006/294/006294036.php
  quote: A weak activity below 5% max was observed in the soleus muscle within the natural balance area.
    Activity was also present yet variable in the medial gastrocnemius muscle within this area.
  provenance: primary_abstract
  confidence: high
  note: The closest number to a soleus quiet-stance band found. Feet are closed (narrow stance), which
    differs from Jiang's model stance.
- id: heroux2014_lateral_gastrocnemius_silent
  name: Lateral gastrocnemius is (almost) silent during standing balance
  category: emg
  muscle: lateral_gastrocnemius
  value:
    typical: rarely_active
  units: qualitative (motor-unit recordings)
  statistic: qualitative finding
  n_subjects: 7
  population: healthy adults (intramuscular wire electrodes)
  condition: two 3-min standing balance trials plus ramp-and-hold contractions
  source:
    citation: Héroux ME, Dakin CJ, Luu BL, Inglis JT, Blouin JS. Absence of lateral gastrocnemius activity
      and differential motor unit behavior in soleus and medial gastrocnemius during standing balance.
      J Appl Physiol. 2014;116(2):140-148.
    doi: null
  found_in: https://pubmedhh.nlm.nih.gov/cgi-bin/abstract.cgi?from=jb&id=24311748
  quote: Lateral gastrocnemius MU activity was rarely observed in standing. The lowest thresholds for
    LG MUs in ramp contractions were 20-35 times higher than SOL and MG MUs (P < 0.001). Compared with
    MUs from the SOL, MG MUs were intermittently active
  provenance: primary_abstract
  confidence: high
  note: Useful for a check that simulated LG activation sits at or near the bottom of its range, with
    SOL tonically and MG intermittently active.
- id: snijders1995_trunk_and_hip_standing
  name: Erector spinae (sacrospinal), gluteus maximus and biceps femoris nearly silent in unconstrained
    standing. Oblique abdominals active
  category: emg
  muscle:
  - erector_spinae
  - gluteus_maximus
  - biceps_femoris
  - internal_oblique
  - external_oblique
  value:
    typical: ES_GMax_BF_practically_no_activity
  units: qualitative
  statistic: qualitative finding
  n_subjects: 6
  population: healthy subjects
  condition: unconstrained, symmetrical, static erect standing vs supine and sitting
  source:
    citation: Snijders CJ, Bakker MP, Vleeming A, Stoeckart R, Stam HJ. Oblique abdominal muscle activity
      in standing and in sitting on hard and soft seats. Clin Biomech. 1995;10(2):73-78.
    doi: 10.1016/0268-0033(95)92042-K
  found_in: https://repub.eur.nl/pub/64525
  quote: The sacrospinal, gluteus maximus and biceps femoris muscles showed practically no activity in
    unconstrained erect posture.
  provenance: primary_abstract
  confidence: high
  note: Supports a low band for the simulated biceps femoris and erector spinae. The abstract also states
    that internal and external oblique activity is significantly higher in standing than supine. No %MVC
    numbers are given.
not_found:
- Panzer et al. 1995, EMG range (min/max) and mode for all eight muscles (BF, MG, LG, SOL, TA, ES, RA1,
  RA2). The paper is not in the stored sources, and Jiang 2016 shows these values only in Fig 5 (an image).
- Warnica et al. 2014 and Günther et al. 2009 originals (their numbers are confirmed only as quoted by
  Jiang 2016).
- Prieto et al. 1996, AP mean velocity, AP RMS distance, AP mean/median power frequency.
- Winter et al. 1998, numeric stiffness, natural frequency and COP-COM error values (abstract truncated
  in the stored copy).
- Loram & Lakie 2002 subject count.
- A canonical public perturbation dataset with response trajectories.
