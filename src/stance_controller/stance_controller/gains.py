"""Feedback gain groups of the paper (Eq 11), the u_ff-search pattern (Eq 12–14), expansion to muscles.

Gains are dimensionless (Eq 10 normalises L by L0 and L̇ by V_max). The 18 gains are ordered
group by group, proportional before derivative: ``GAIN_NAMES = ('kp_lumbar_ext', 'kd_lumbar_ext',
'kp_lumbar_flex', …, 'kp_biarticular', 'kd_biarticular')``; arrays of shape (B, 18) use this order.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from stance_sim.errors import PresetError

#: The nine muscle groups of Eq 11 and the 18 gain names, in the order of (B, 18) gain arrays
#: (defined with the graph's contract: they are the controller's ``gains.<name>`` parameters).
from stance_sim.schema.contract import GAIN_GROUPS as GROUPS, GAIN_NAMES  # noqa: E402
#: The 9 group gains of the force-feedback (kf) and integral (ki) pathways, GROUPS order.
from stance_sim.schema.contract import FORCE_GAIN_NAMES, INTEGRAL_GAIN_NAMES  # noqa: E402
from stance_sim.schema.controller_params import per_muscle  # noqa: E402
#: Eq 12–14 scale of each group relative to the extensor gains (P, D).
PATTERN_SCALE: dict[str, float] = {
    g: (0.2 if g == "biarticular" else 1.0 if g.endswith("_ext") else 0.5) for g in GROUPS
}


def pd_pattern(P: float | np.ndarray, D: float | np.ndarray) -> dict[str, float | np.ndarray]:
    """Gains of the u_ff search (Eq 12–14): extensors (P, D), flexors (0.5P, 0.5D), biarticular (0.2P, 0.2D).

    Reading of the printed equations: Eq 12 lists ``k_{d-a-ex}`` among the gains equal to P and
    ``k_{p-l-ex}`` among those equal to D; these are typos for ``k_{p-a-ex}`` and ``k_{d-l-ex}``
    (otherwise the ankle-extensor kp and the lumbar-extensor kd would be undefined). Eq 13 has the
    same two typos for the flexors, read the same way. (Eq 11 also labels the ankle-flexor line
    "hip flexor"; read as ankle flexor.) P and D may be scalars or (B,) arrays.
    """
    P = np.asarray(P, dtype=float) if np.ndim(P) else float(P)
    D = np.asarray(D, dtype=float) if np.ndim(D) else float(D)
    out: dict[str, float | np.ndarray] = {}
    for g in GROUPS:
        s = PATTERN_SCALE[g]
        out[f"kp_{g}"] = s * P
        out[f"kd_{g}"] = s * D
    return out


def gains_to_array(gains: Mapping[str, float | np.ndarray] | np.ndarray) -> np.ndarray:
    """(B, 18) float array in GAIN_NAMES order from a mapping (scalars or (B,) values) or an array."""
    if isinstance(gains, Mapping):
        missing = [n for n in GAIN_NAMES if n not in gains]
        unknown = [n for n in gains if n not in GAIN_NAMES]
        if missing or unknown:
            raise PresetError(f"gains: missing {missing}, unknown {unknown} (expected {len(GAIN_NAMES)} "
                              f"names {GAIN_NAMES})")
        cols = [np.atleast_1d(np.asarray(gains[n], dtype=float)) for n in GAIN_NAMES]
        try:
            arr = np.stack(np.broadcast_arrays(*cols), axis=-1)
        except ValueError as exc:
            raise PresetError(f"gains: values do not share one batch shape ({exc})") from None
    else:
        arr = np.asarray(gains, dtype=float)
        if arr.ndim == 1:
            arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != len(GAIN_NAMES):
        raise PresetError(f"gains: expected shape (B, {len(GAIN_NAMES)}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = sorted({GAIN_NAMES[j] for j in np.argwhere(~np.isfinite(arr))[:, 1]})
        raise PresetError(f"gains: non-finite values for {bad}")
    return arr


def group_indices(groups: Sequence[str]) -> np.ndarray:
    """Index into GROUPS (M,) of each muscle's group name; raises PresetError on unknown names."""
    try:
        return np.array([GROUPS.index(g) for g in groups], dtype=int)
    except ValueError:
        unknown = sorted({g for g in groups if g not in GROUPS})
        raise PresetError(f"groups: unknown muscle group names {unknown} (known: {GROUPS})") from None


def expand_gains(gains: Mapping[str, float | np.ndarray] | np.ndarray,
                 groups: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Per-muscle gains (kp (B,M), kd (B,M)) from 18 group gains and each muscle's group name (M,).

    ``groups`` is the model's per-muscle group list (``StanceModel.groups``, M = 70).
    """
    arr = gains_to_array(gains)
    gi = group_indices(groups)
    kp = arr[:, 0::2][:, gi]
    kd = arr[:, 1::2][:, gi]
    return kp, kd


def expand_group_gains(values9: np.ndarray | Sequence[float], model) -> np.ndarray:
    """Per-muscle values (70,) (or (B, 70) from (B, 9)) from one value per group (GROUPS order, e.g.
    FORCE_GAIN_NAMES / INTEGRAL_GAIN_NAMES): a muscle takes its group's value, as kp/kd do.
    ``model``: a StanceModel (its ``groups``) or the per-muscle group names themselves."""
    v = np.asarray(values9, dtype=float)
    if v.ndim not in (1, 2) or v.shape[-1] != len(GROUPS):
        raise PresetError(f"group gains: expected {len(GROUPS)} values (one per group {GROUPS}), got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise PresetError("group gains: non-finite values")
    return per_muscle(v, getattr(model, "groups", model))
