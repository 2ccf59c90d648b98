"""Stateless compiled pieces of the controller's feedback law (paper Eq 5, 9–11).

The law itself, per muscle i of one simulation, from delayed samples of MT length L (m) and
lengthening velocity L̇ (m/s), is :func:`stance_controller.control_kernel.law_row`:

    e_i = clip(u_ff,i + kp_i·(L_i − L0_i)/L0_i + kd_i·(L̇_i − L̇0_i)/V_max,i [+ drive_i],  0.01, 1)

L0 = MT lengths at the objective posture (m), L̇0 the reference velocity (0 in the paper), V_max =
vmax·l_o (m/s). This module holds what it is built from: the clip (:func:`bounded`), the
vestibular/visual drive (:func:`channel_drive_row`, :mod:`stance_controller.channels`), and the
sensory noise added to the sensing of tick k before it enters its delay line (:func:`sensed_row`:
L + sd_L·L0·n, L̇ + sd_L̇·V_max·n, with n keyed on (seed, k, muscle), :mod:`stance_sim.physics.noise`; white
or low-pass coloured; :func:`sensed_channel` for a channel's two signals).
"""
from __future__ import annotations

import numpy as np

from stance_sim.physics import noise
from stance_sim.physics.constants import ACTIVATION_MIN
from stance_sim.physics.kernels import jit

#: Activation bounds: excitations are clipped to them (what the controller sends is what acts).
U_MIN, U_MAX = ACTIVATION_MIN, 1.0


@jit
def bounded(e):
    """e clipped to [U_MIN, U_MAX] (NaN stays NaN)."""
    if e != e:
        return e
    if e < U_MIN:
        return U_MIN
    if e > U_MAX:
        return U_MAX
    return e


@jit
def channel_drive_row(gains, z_vest, z_vis, refs, use, out):
    """Vestibular and visual drive (M,) of one simulation into ``out``:

        drive_i = gv_p,i·(θ − θ_ref) + gv_d,i·θ̇ + gs_p,i·(x − x_ref) + gs_d,i·ẋ

    gains (4, M) [vestibular on pitch (1/rad), on pitch rate (s/rad), visual on head AP position
    (1/m), on head AP velocity (s/m)], z_vest = (θ rad, θ̇ rad/s) and z_vis = (x m, ẋ m/s) as
    delayed by their channels, refs = (θ_ref, x_ref) of the objective posture; a channel whose
    ``use`` flag is 0 adds nothing (not even 0·NaN)."""
    dv = z_vest[0] - refs[0]
    ds = z_vis[0] - refs[1]
    for i in range(out.shape[0]):
        d = 0.0
        if use[0] != 0:
            d = gains[0, i] * dv + gains[1, i] * z_vest[1]
        if use[1] != 0:
            d = d + (gains[2, i] * ds + gains[3, i] * z_vis[1])
        out[i] = d


@jit
def sensed_channel(z, seed, k, stream, cpar, state, out):
    """The channel sensing z = (value, rate) of tick k as perceived: + (sd_p·n₀, sd_d·n₁), n keyed
    on (seed, k, stream, 0/1); cpar = [sd_p, sd_d, a, b] (units of the channel; 0: no noise)."""
    if cpar[0] > 0.0 or cpar[1] > 0.0:
        noise.noise_row(seed, k, stream, cpar[2], cpar[3], state, out)
        out[0] = z[0] + cpar[0] * out[0]
        out[1] = z[1] + cpar[1] * out[1]
    else:
        out[0] = z[0]
        out[1] = z[1]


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
