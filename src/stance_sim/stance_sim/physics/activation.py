"""Muscle activation dynamics (paper Eq 3–4; OpenSim first-order activation model).

    ȧ = (ũ − ã) / δ,   δ = t_act·(0.5 + 1.5·ã) if ũ > ã (activation), else t_dact / (0.5 + 1.5·ã)

with ũ = clip(u, a_min, 1) and ã = clip(a, a_min, 1) (OpenSim 3.x behaviour: the excitation is
clipped too, so the state never winds up below a_min). Times in seconds, a and u dimensionless.
All functions are elementwise over arrays of any shape (typically (B, 70)); u is the excitation
acting at this instant (the transmission delay is applied upstream).

This module is the readable reference; the plant's compiled tick runs the same update per
simulation (:func:`stance_sim.physics.kernels.activation_row`).
"""
from __future__ import annotations

import numpy as np

from .constants import ACTIVATION_MIN

__all__ = ["T_ACT", "T_DACT", "A_MIN", "activation_time_constant", "activation_derivative",
           "activation_step"]

T_ACT = 0.020   #: activation time constant [s] (paper Eq 4)
T_DACT = 0.040  #: deactivation time constant [s]
A_MIN = ACTIVATION_MIN  #: minimum activation (OpenSim Millard default)


def _check(t_act: float, t_dact: float, a_min: float) -> None:
    if not t_act > 0.0:
        raise ValueError(f"t_act must be > 0 s, got {t_act}")
    if not t_dact > 0.0:
        raise ValueError(f"t_dact must be > 0 s, got {t_dact}")
    if not 0.0 <= a_min < 1.0:
        raise ValueError(f"a_min must be in [0, 1), got {a_min}")


def activation_time_constant(a: np.ndarray, u: np.ndarray, t_act: float = T_ACT,
                             t_dact: float = T_DACT) -> np.ndarray:
    """δ(a, u) [s] for already-clipped a and u (activation branch iff u > a)."""
    s = 0.5 + 1.5 * a
    return np.where(u > a, t_act * s, t_dact / s)


def activation_derivative(a, u, t_act: float = T_ACT, t_dact: float = T_DACT,
                          a_min: float = A_MIN) -> np.ndarray:
    """ȧ [1/s] at activation a and excitation u (both clipped to [a_min, 1] first)."""
    _check(t_act, t_dact, a_min)
    a = np.clip(np.asarray(a, dtype=float), a_min, 1.0)
    u = np.clip(np.asarray(u, dtype=float), a_min, 1.0)
    return (u - a) / activation_time_constant(a, u, t_act, t_dact)


def activation_step(a, u, dt: float, t_act: float = T_ACT, t_dact: float = T_DACT,
                    a_min: float = A_MIN) -> np.ndarray:
    """Advance activation over dt [s] with u held (exponential-midpoint update).

    τ1 = δ(a_n, ũ); a_½ = ũ + (a_n − ũ)·e^(−dt/2τ1); τ2 = δ(a_½, ũ); a_n+1 = ũ + (a_n − ũ)·e^(−dt/τ2).
    Unconditionally stable, monotone, never crosses ũ, second order. Returns a_n+1 in [a_min, 1].
    """
    _check(t_act, t_dact, a_min)
    if not dt > 0.0:
        raise ValueError(f"dt must be > 0 s, got {dt}")
    a = np.clip(np.asarray(a, dtype=float), a_min, 1.0)
    u = np.clip(np.asarray(u, dtype=float), a_min, 1.0)
    # the branch is fixed over the step: the update cannot cross u
    act = u > a
    diff = a - u
    tau1 = np.where(act, t_act * (0.5 + 1.5 * a), t_dact / (0.5 + 1.5 * a))
    a_half = u + diff * np.exp(-0.5 * dt / tau1)
    tau2 = np.where(act, t_act * (0.5 + 1.5 * a_half), t_dact / (0.5 + 1.5 * a_half))
    return u + diff * np.exp(-dt / tau2)
