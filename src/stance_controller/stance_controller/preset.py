"""Controller presets: re-export of :mod:`stance_sim.preset` (the loader lives where the plant and
the controllers both reach it)."""
from stance_sim.preset import *  # noqa: F401,F403
from stance_sim.preset import (  # noqa: F401  (names with a leading underscore or not in __all__)
    JOINT_NAMES, KINDS, MODELS, MUSCLE_SETS, N_PAIRS, TOP_KEYS, Preset, default_preset_path,
    initial_state, load_preset, presets_dir, resolve_preset, save_preset, validate, validate_delays,
    validate_gains, validate_posture, validate_uff,
)
