# Reference ranges for quiet-standing muscle activity, as fractions of MVC (0-1), per measured
# muscle. `range: [low, high]`; null = bound unknown (that side cannot be compared).
# Jiang et al. 2016 (Fig 5, Table 3) compared against Panzer, Bandinelli & Hallett 1995
# (Arch Phys Med Rehabil 76(2):151-157, doi 10.1016/S0003-9993(95)80024-7); those ranges are not
# available in any stored source (Jiang shows them only in a figure), so they are null here.
# Replace this file (stance-eval report --emg-ranges FILE) when the Panzer values are at hand.
# Only bounds read verbatim in a source are filled in; `source_id` refers to
# stance_eval/data/human_reference.yaml.
units: fraction of MVC
muscles:
  biceps_femoris:
    range: [null, null]
    source_id: panzer1995_emg_biceps_femoris
    note: Panzer 1995 range not found in stored sources
  medial_gastrocnemius:
    range: [null, null]
    source_id: panzer1995_emg_medial_gastrocnemius
    note: Panzer 1995 range not found in stored sources
  lateral_gastrocnemius:
    range: [null, null]
    source_id: panzer1995_emg_lateral_gastrocnemius
    note: Panzer 1995 range not found in stored sources
  soleus:
    range: [null, 0.05]
    source_id: okada_fujiwara_soleus_natural_stance
    note: 'Upper bound only: "A weak activity below 5% max was observed in the soleus muscle within the natural balance area" (Okada & Fujiwara, feet closed). Not the Panzer range Jiang used.'
  tibialis_anterior:
    range: [null, null]
    source_id: panzer1995_emg_tibialis_anterior
    note: Panzer 1995 range not found in stored sources
  erector_spinae:
    range: [null, null]
    source_id: panzer1995_emg_erector_spinae
    note: Panzer 1995 range not found in stored sources
  rectus_abdominis_1:
    range: [null, null]
    source_id: panzer1995_emg_rectus_abdominis_1
    note: Panzer 1995 range not found in stored sources
  rectus_abdominis_2:
    range: [null, null]
    source_id: panzer1995_emg_rectus_abdominis_2
    note: Panzer 1995 range not found in stored sources
