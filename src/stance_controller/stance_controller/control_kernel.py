"""One control tick of the delayed neural controller as compiled code, shared by every runner.

The compiled episode (:mod:`stance_controller.episode_kernel`), :class:`~stance_controller.neural.NeuralController`
(direct mode, tick by tick) and :class:`~stance_controller.neural.StreamingController` (the node)
all call :func:`control_row` for one simulation and tick, with:

  law    :class:`Law`, the parameters of B simulations (arrays (B, M) unless noted):
           u_ff, kp, kd, L0 (m), Ldot0 (m/s), v_max (m/s); chan_gains (B, 4, M), chan_refs (B, 2)
           (θ_ref rad, x_ref m), chan_use (B, 2) int flags (stance_controller.channels);
           seeds (B,) int64 noise seeds, spar (6,) proprioceptive noise [sd_L, a, b, sd_L̇, a, b],
           cpar (2, 4) channel noise [sd_p, sd_d, a, b]
  state  :class:`ControlState`: lines (:class:`stance_controller.schedule.Lines`), the noise
           filters sense_noise (B, 2, M) and chan_noise (B, 2, 2), the pre-fill sensing pre_L
           (B, M) m and pre_z (B, 4) = (θ(0), 0, x(0), 0)

Per tick k of simulation b (:mod:`stance_controller.schedule` says which sample acts when):
  1. perceive: sensory noise of tick k on L, L̇ (:func:`feedback.sensed_row`) and, when the row
     uses a channel, on (θ, θ̇) and (x, ẋ) (:func:`feedback.sensed_channel`);
  2. each pathway's line gives its delayed sample;
  3. the law (:func:`law_row`, paper Eq 5, 9–11 plus the channels' drive) gives the excitation;
  4. the transmission line gives the excitation that acts now (streamed: the one computed now).
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from stance_sim.kernels import jit
from stance_sim.noise import STREAM_VESTIBULAR, STREAM_VISUAL

from .feedback import bounded, channel_drive_row, sensed_channel, sensed_row
from .schedule import PROPRIOCEPTIVE, TRANSMISSION, VESTIBULAR, VISUAL, line_exchange, line_fill

Law = namedtuple("Law", ("u_ff", "kp", "kd", "L0", "Ldot0", "v_max", "chan_gains", "chan_refs", "chan_use",
                         "seeds", "spar", "cpar"))
ControlState = namedtuple("ControlState", ("lines", "sense_noise", "chan_noise", "pre_L", "pre_z"))


def new_state(lines, n_sims: int, n_muscles: int) -> ControlState:
    """A :class:`ControlState` around fresh ``lines`` (pre-fill it with :func:`prefill_row`)."""
    B, M = int(n_sims), int(n_muscles)
    return ControlState(lines, np.zeros((B, 2, M)), np.zeros((B, 2, 2)), np.zeros((B, M)), np.zeros((B, 4)))


@jit
def uses_channels(law, b):
    """True when simulation b has a vestibular or visual gain."""
    return law.chan_use[b, 0] != 0 or law.chan_use[b, 1] != 0


@jit
def law_row(law, b, L, Ld, z, out):
    """Excitation (M,) of simulation b from delayed samples L (m), L̇ (m/s) and, with channels,
    z (4,) = (θ, θ̇, x, ẋ):  clip(u_ff + kp·(L − L0)/L0 + kd·(L̇ − L̇0)/V_max [+ drive], 0.01, 1)."""
    u_ff, kp, kd, L0, Ldot0, v_max = law.u_ff[b], law.kp[b], law.kd[b], law.L0[b], law.Ldot0[b], law.v_max[b]
    chan = uses_channels(law, b)
    drive = np.empty(out.shape[0] if chan else 0)
    if chan:
        channel_drive_row(law.chan_gains[b], z[0:2], z[2:4], law.chan_refs[b], law.chan_use[b], drive)
    for i in range(out.shape[0]):
        e = u_ff[i] + kp[i] * ((L[i] - L0[i]) / L0[i]) + kd[i] * ((Ld[i] - Ldot0[i]) / v_max[i])
        if chan:
            e = e + drive[i]
        out[i] = bounded(e)


@jit
def prefill_row(law, st, b, L, z, out):
    """Start simulation b: the pre-fill sensing is L (M,) m at zero velocity and, with channels,
    (θ, 0), (x, 0) of z (4,); every line is filled with it, the transmission line with the
    excitation it gives (also written into ``out``), and the noise filters are reset."""
    M = L.shape[0]
    lines = st.lines
    sample = np.zeros(2 * M)
    for i in range(M):
        sample[i] = L[i]
        st.pre_L[b, i] = L[i]
    line_fill(lines, b, PROPRIOCEPTIVE, sample)
    st.pre_z[b, 0] = z[0]
    st.pre_z[b, 1] = 0.0
    st.pre_z[b, 2] = z[2]
    st.pre_z[b, 3] = 0.0
    line_fill(lines, b, VESTIBULAR, st.pre_z[b, 0:2])
    line_fill(lines, b, VISUAL, st.pre_z[b, 2:4])
    law_row(law, b, L, sample[M:], st.pre_z[b], out)
    line_fill(lines, b, TRANSMISSION, out)
    st.sense_noise[b] = 0.0
    st.chan_noise[b] = 0.0


@jit
def pretick_row(law, st, b, out):
    """The excitation computed at a tick whose every sample is still the pre-fill one (a
    streamed controller's ticks 0 … d − 1, see :mod:`stance_controller.schedule`)."""
    M = out.shape[0]
    law_row(law, b, st.pre_L[b], np.zeros(M), st.pre_z[b], out)


@jit
def perceive_row(law, st, b, k, L, Ld, z, sample, sz):
    """The sensing of tick k as perceived: L, L̇ (+ noise) into sample[:M], sample[M:] and, when the
    row uses a channel, (θ, θ̇, x, ẋ) (+ noise) into sz (4,)."""
    M = L.shape[0]
    sp = law.spar
    if sp[0] > 0.0 or sp[3] > 0.0:
        sensed_row(L, Ld, law.L0[b], law.v_max[b], law.seeds[b], k, sp, st.sense_noise[b], sample[:M], sample[M:])
    else:
        for i in range(M):
            sample[i] = L[i]
            sample[M + i] = Ld[i]
    if uses_channels(law, b):
        sensed_channel(z[0:2], law.seeds[b], k, STREAM_VESTIBULAR, law.cpar[0], st.chan_noise[b, 0], sz[0:2])
        sensed_channel(z[2:4], law.seeds[b], k, STREAM_VISUAL, law.cpar[1], st.chan_noise[b, 1], sz[2:4])


@jit
def control_row(law, st, b, k, L, Ld, z, out):
    """One control tick k of simulation b (module docstring): sensing L (M,) m, L̇ (M,) m/s and
    channel inputs z (4,) (read only when the row uses a channel) → ``out`` (M,), the excitation
    that acts at tick k (direct mode) or at k + lead (streamed lines)."""
    M = L.shape[0]
    lines = st.lines
    work = np.empty(5 * M + 8)
    sample = work[0:2 * M]
    delayed = work[2 * M:4 * M]
    e = work[4 * M:5 * M]
    sz = work[5 * M:5 * M + 4]
    dz = work[5 * M + 4:5 * M + 8]
    perceive_row(law, st, b, k, L, Ld, z, sample, sz)
    line_exchange(lines, b, PROPRIOCEPTIVE, sample, delayed)
    if uses_channels(law, b):
        line_exchange(lines, b, VESTIBULAR, sz[0:2], dz[0:2])
        line_exchange(lines, b, VISUAL, sz[2:4], dz[2:4])
    law_row(law, b, delayed[:M], delayed[M:], dz, e)
    line_exchange(lines, b, TRANSMISSION, e, out)


@jit
def prefill_rows(law, st, L, z, out):
    """:func:`prefill_row` for every simulation: L (B, M), z (B, 4) → out (B, M)."""
    for b in range(L.shape[0]):
        prefill_row(law, st, b, L[b], z[b], out[b])


@jit
def control_rows(law, st, k, L, Ld, z, out):
    """:func:`control_row` of tick k for every simulation: L, L̇ (B, M), z (B, 4) → out (B, M)."""
    for b in range(L.shape[0]):
        control_row(law, st, b, k, L[b], Ld[b], z[b], out[b])


@jit
def law_rows(law, L, Ld, z, out):
    """:func:`law_row` for every simulation, from samples given directly (no lines, no noise)."""
    for b in range(L.shape[0]):
        law_row(law, b, L[b], Ld[b], z[b], out[b])


@jit
def perceive_rows(law, st, k, L, Ld, z, sample, sz):
    """:func:`perceive_row` of tick k for every simulation: sample (B, 2M), sz (B, 4)."""
    for b in range(L.shape[0]):
        perceive_row(law, st, b, k, L[b], Ld[b], z[b], sample[b], sz[b])
