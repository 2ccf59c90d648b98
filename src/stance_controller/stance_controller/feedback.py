"""The controller's feedback law as one stateless compiled core (paper Eq 5, 9–11).

Per muscle i of one simulation, from a (delayed) sensing of MT length L (m) and lengthening
velocity L̇ (m/s):

    e_i = clip(u_ff,i + kp_i·(L_i − L0_i)/L0_i + kd_i·(L̇_i − L̇0_i)/V_max,i,  0.01, 1)

L0 = MT lengths at the objective posture (m), L̇0 the reference velocity (0 in the paper), V_max =
vmax·l_o (m/s). Sensory noise (:func:`sensed_row`) is added to the sensing of tick k before it
enters the τ_fb line: L + sd_L·L0·n, L̇ + sd_L̇·V_max·n, with n keyed on (seed, k, muscle)
(:mod:`stance_sim.noise`; white or low-pass coloured). Direct-mode episodes (compiled, :mod:`stance_controller.episode_kernel`), the
batched :class:`~stance_controller.neural.NeuralController` and the live controller node all call
:func:`feedback_row`, so the same sensing gives the same excitation bit for bit everywhere.

  from stance_controller.feedback import feedback_excitation
  e = feedback_excitation(L, Ldot, u_ff, kp, kd, L0, Ldot0, v_max)    # all (B, M) → (B, M)
"""
from __future__ import annotations

import numpy as np

from stance_sim import noise
from stance_sim.constants import ACTIVATION_MIN
from stance_sim.kernels import jit

#: Activation bounds: excitations are clipped to them (what the controller sends is what acts).
U_MIN, U_MAX = ACTIVATION_MIN, 1.0


@jit
def feedback_row(L, Ldot, u_ff, kp, kd, L0, Ldot0, v_max, out):
    """Excitation (M,) of one simulation from its sensing L (m), L̇ (m/s) into ``out`` (see module)."""
    for i in range(L.shape[0]):
        e = u_ff[i] + kp[i] * ((L[i] - L0[i]) / L0[i]) + kd[i] * ((Ldot[i] - Ldot0[i]) / v_max[i])
        if e != e:
            out[i] = e
        elif e < U_MIN:
            out[i] = U_MIN
        elif e > U_MAX:
            out[i] = U_MAX
        else:
            out[i] = e


@jit
def _feedback_rows(L, Ldot, u_ff, kp, kd, L0, Ldot0, v_max, out):
    for b in range(L.shape[0]):
        feedback_row(L[b], Ldot[b], u_ff[b], kp[b], kd[b], L0[b], Ldot0[b], v_max[b], out[b])


def feedback_excitation(L, Ldot, u_ff, kp, kd, L0, Ldot0, v_max) -> np.ndarray:
    """:func:`feedback_row` over B rows: every argument (B, M) float64 → excitation (B, M)."""
    args = [np.ascontiguousarray(a, dtype=float) for a in (L, Ldot, u_ff, kp, kd, L0, Ldot0, v_max)]
    out = np.empty(args[0].shape)
    _feedback_rows(*args, out)
    return out


@jit
def _noisy(x, scale, sd, seed, k, stream, a, b, state, out):
    """out = x + sd·scale·n (n: one tick of a noise channel); out = x when sd is 0."""
    if sd > 0.0:
        noise.noise_row(seed, k, stream, a, b, state, out)
        for j in range(x.shape[0]):
            out[j] = x[j] + sd * scale[j] * out[j]
    else:
        for j in range(x.shape[0]):
            out[j] = x[j]


@jit
def sensed_row(L, Ld, L0, v_max, seed, k, spar, state, out_L, out_Ld):
    """The sensing of tick k as the controller perceives it: L + sd_L·L0·n_L, L̇ + sd_L̇·V_max·n_L̇
    (spar = [sd_L, a, b, sd_L̇, a, b]; state (2, M) the coloured filters; units m, m/s)."""
    _noisy(L, L0, spar[0], seed, k, noise.STREAM_LENGTH, spar[1], spar[2], state[0], out_L)
    _noisy(Ld, v_max, spar[3], seed, k, noise.STREAM_VELOCITY, spar[4], spar[5], state[1], out_Ld)


def sensory_parameters(sensory_noise, period: float) -> np.ndarray:
    """[sd_L, a, b, sd_L̇, a, b] of (NoiseChannel on L, NoiseChannel on L̇) (zeros: none)."""
    if sensory_noise is None:
        return np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    length, velocity = sensory_noise
    return np.concatenate([length.packed(period), velocity.packed(period)])
