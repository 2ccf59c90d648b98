"""Delayed neural controller of the paper (Eq 5, 9–11): u = u_ff + PD on delayed muscle–tendon lengths.

Per simulation b and muscle i, at control tick k (t_k = k·period):

    e_k    = u_ff + kp·(L_k − L0)/L0 + kd·(L̇_k − L̇0)/V_max        (computed from the sensing of tick k)
    u_k    = e_{k − n_fb − n_trans}                                 (the excitation acting at tick k)

with n_fb = τ_fb/period and n_trans = τ_trans/period (``stance_sim.timing.ticks``), the sensing
before t = 0 taken as (L_initial, L̇ = 0). The sensed signals pass through a τ_fb line, the
computed excitation through a τ_trans line (so a gain change acts on sensing already in flight).
L, L0 in m; L̇, L̇0, V_max in m/s (V_max = vmax·l_o, vmax = 10 l_o/s; lengthening positive).
The excitation is clipped to the activation bounds [0.01, 1] (U_MIN, U_MAX; the activation model
clips the same way, OpenSim 3.3), so what the controller publishes is what acts. The law itself
is :func:`stance_controller.feedback.feedback_row`, shared with direct-mode episodes and the node.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from stance_sim.timing import ticks

from .channels import STREAMS, channel_use, noise_parameters
from .delay import DelayLine
from .feedback import (U_MAX, U_MIN, feedback_excitation, feedback_excitation_channels, sensed_channel, sensed_row,
                       sensory_parameters)

__all__ = ["NeuralController", "expand_pairs", "U_MIN", "U_MAX"]


def expand_pairs(values: np.ndarray, pair_index: Sequence[int] | np.ndarray) -> np.ndarray:
    """Per-muscle values (B, M) from per-pair values (B, P) (or (P,)) and the model's pair_index (M,)."""
    v = np.asarray(values, dtype=float)
    idx = np.asarray(pair_index)
    if v.ndim == 1:
        v = v[None, :]
    if v.ndim != 2:
        raise ValueError(f"expand_pairs: values must have shape (B, P), got {v.shape}")
    if idx.ndim != 1 or not np.issubdtype(idx.dtype, np.integer):
        raise ValueError(f"expand_pairs: pair_index must be a 1-D int array, got {idx.dtype} {idx.shape}")
    if idx.size and (idx.min() < 0 or idx.max() >= v.shape[1]):
        raise ValueError(f"expand_pairs: pair_index values must lie in [0, {v.shape[1]}), "
                         f"got range [{idx.min()}, {idx.max()}]")
    return v[:, idx]


class NeuralController:
    """Batched controller of B simulations × M muscles (see module docstring for the law)."""

    def __init__(self, n_sims: int, n_muscles: int, period: float, tau_fb: float, tau_trans: float,
                 u_ff: np.ndarray, kp: np.ndarray, kd: np.ndarray, L0: np.ndarray,
                 v_max: np.ndarray, Ldot0: np.ndarray | float = 0.0, sensory_noise=None,
                 noise_seed: int | np.ndarray = 0, channel_gains: np.ndarray | None = None,
                 channel_refs: np.ndarray | None = None, channel_delays: tuple[float, float] = (0.0, 0.0),
                 channel_noise=None) -> None:
        """period, tau_fb, tau_trans in s; u_ff, kp, kd, L0 (m) broadcastable to (B, M);
        v_max (M,) or (B, M) in m/s; Ldot0 (m/s, default 0 as in the paper). ``sensory_noise``:
        (NoiseChannel on L as a fraction of L0, NoiseChannel on L̇ as a fraction of V_max) or None,
        keyed on (``noise_seed``, sensing tick, muscle) — the same draws as direct mode; one seed
        or one per simulation (B,). Vestibular/visual channels (:mod:`stance_controller.channels`):
        ``channel_gains`` (B, 4, M) per-muscle gains (None: none), ``channel_refs`` (B, 2) set
        points (θ_ref rad, x_ref m), ``channel_delays`` (s, s) their sensory delays,
        ``channel_noise`` ((NoiseChannel θ, θ̇), (NoiseChannel x, ẋ)) or None."""
        self.n_sims = int(n_sims)
        self.n_muscles = int(n_muscles)
        self.period = float(period)
        self.tau_fb = float(tau_fb)
        self.tau_trans = float(tau_trans)
        self.n_fb = ticks(tau_fb, period)
        self.n_trans = ticks(tau_trans, period)
        self.shape = (self.n_sims, self.n_muscles)
        self.v_max = self._arr(v_max, "v_max", positive=True)
        self.set_params(u_ff=u_ff, kp=kp, kd=kd, L0=L0, Ldot0=Ldot0)
        self._sense = DelayLine(self.n_fb, (2,) + self.shape)
        self._trans = DelayLine(self.n_trans, self.shape)
        self._ready = False
        self._spar = sensory_parameters(sensory_noise, self.period)
        self.noise_seeds = np.broadcast_to(np.asarray(noise_seed, dtype=np.int64), (self.n_sims,)).copy()
        self._noise_state = np.zeros((self.n_sims, 2, self.n_muscles))
        self._tick = 0
        B = self.n_sims
        cg = np.zeros((B, 4, self.n_muscles)) if channel_gains is None else \
            np.broadcast_to(np.asarray(channel_gains, dtype=float), (B, 4, self.n_muscles)).copy()
        if not np.all(np.isfinite(cg)):
            raise ValueError("NeuralController: channel_gains has non-finite values")
        self.channel_gains = cg
        self.channel_use = channel_use(cg)
        self.channel_refs = np.zeros((B, 2)) if channel_refs is None else \
            np.broadcast_to(np.asarray(channel_refs, dtype=float), (B, 2)).copy()
        self.channel_ticks = tuple(ticks(t, period) for t in channel_delays)
        self._cpar = np.zeros((2, 4)) if channel_noise is None else noise_parameters(channel_noise, self.period)
        self._ch_lines = tuple(DelayLine(n, (B, 2)) for n in self.channel_ticks)
        self._ch_state = np.zeros((B, 2, 2))

    @property
    def total_delay_ticks(self) -> int:
        """n_fb + n_trans: ticks between a sensing and the excitation computed from it acting."""
        return self.n_fb + self.n_trans

    def _arr(self, x: np.ndarray | float, name: str, positive: bool = False) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        try:
            a = np.broadcast_to(a, self.shape).copy()
        except ValueError:
            raise ValueError(f"NeuralController: {name} of shape {np.shape(x)} does not broadcast to "
                             f"(n_sims, n_muscles) = {self.shape}") from None
        if not np.all(np.isfinite(a)):
            raise ValueError(f"NeuralController: {name} has non-finite values")
        if positive and np.any(a <= 0):
            raise ValueError(f"NeuralController: {name} must be > 0")
        return a

    def set_params(self, u_ff: np.ndarray | None = None, kp: np.ndarray | None = None,
                   kd: np.ndarray | None = None, L0: np.ndarray | None = None,
                   Ldot0: np.ndarray | float | None = None) -> None:
        """Replace any of u_ff, kp, kd, L0 (m), Ldot0 (m/s); they act on sensing from this tick's
        output of the τ_fb line on (excitations already in the τ_trans line are kept)."""
        if u_ff is not None:
            self.u_ff = self._arr(u_ff, "u_ff")
        if kp is not None:
            self.kp = self._arr(kp, "kp")
        if kd is not None:
            self.kd = self._arr(kd, "kd")
        if L0 is not None:
            self.L0 = self._arr(L0, "L0", positive=True)
        if Ldot0 is not None:
            self.Ldot0 = self._arr(Ldot0, "Ldot0")

    @property
    def uses_channels(self) -> bool:
        """True when some simulation has a non-zero vestibular or visual gain."""
        return bool(self.channel_use.any())

    def channel_inputs_sensed(self, z: np.ndarray, tick: int) -> tuple[np.ndarray, np.ndarray]:
        """Channel inputs z (B, 4) = (θ rad, θ̇ rad/s, x m, ẋ m/s) of ``tick`` as perceived (with
        their noise; call ticks in order): (vestibular (B, 2), visual (B, 2))."""
        z = np.asarray(z, dtype=float)
        if z.shape != (self.n_sims, 4):
            raise ValueError(f"NeuralController: channel inputs must have shape ({self.n_sims}, 4), got {z.shape}")
        out = np.empty((2, self.n_sims, 2))
        for b in range(self.n_sims):
            for c in range(2):
                sensed_channel(np.ascontiguousarray(z[b, 2 * c:2 * c + 2]), self.noise_seeds[b], int(tick), STREAMS[c],
                               self._cpar[c], self._ch_state[b, c], out[c, b])
        return out[0], out[1]

    def excitation_from(self, L: np.ndarray, Ldot: np.ndarray, z_vest: np.ndarray | None = None,
                        z_vis: np.ndarray | None = None) -> np.ndarray:
        """Excitation (B, M) of already perceived (noisy, delayed) inputs: proprioceptive L (m),
        L̇ (m/s) and, when the channels are used, z_vest (B, 2) and z_vis (B, 2)."""
        if not self.uses_channels:
            return feedback_excitation(L, Ldot, self.u_ff, self.kp, self.kd, self.L0, self.Ldot0, self.v_max)
        return feedback_excitation_channels(L, Ldot, self.u_ff, self.kp, self.kd, self.L0, self.Ldot0, self.v_max,
                                            self.channel_gains, z_vest, z_vis, self.channel_refs, self.channel_use)

    def _check(self, x: np.ndarray, name: str) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        if a.shape != self.shape:
            raise ValueError(f"NeuralController: {name} must have shape {self.shape}, got {a.shape}")
        return a

    @property
    def noisy(self) -> bool:
        """True when sensory noise is on."""
        return bool(self._spar[0] > 0.0 or self._spar[3] > 0.0)

    def sensed(self, L: np.ndarray, Ldot: np.ndarray, tick: int) -> tuple[np.ndarray, np.ndarray]:
        """The sensing (B, M) of ``tick`` as perceived, with sensory noise (call ticks in order:
        coloured noise keeps a filter state). Without noise, the inputs themselves."""
        if not self.noisy:
            return L, Ldot
        out_L = np.empty(self.shape)
        out_Ld = np.empty(self.shape)
        for b in range(self.n_sims):
            sensed_row(np.ascontiguousarray(L[b]), np.ascontiguousarray(Ldot[b]), self.L0[b], self.v_max[b],
                       self.noise_seeds[b], int(tick), self._spar, self._noise_state[b], out_L[b], out_Ld[b])
        return out_L, out_Ld

    def excitation_for_future(self, L: np.ndarray, Ldot: np.ndarray, tick: int | None = None) -> np.ndarray:
        """Excitation (B, M) computed from the sensing (L m, L̇ m/s) of tick k; it acts at tick
        k + n_fb + n_trans (the live node stamps it with that time). With sensory noise, pass
        ``tick`` = k (ticks in order); without it the call is stateless."""
        L = self._check(L, "L")
        Ldot = self._check(Ldot, "Ldot")
        if tick is not None:
            L, Ldot = self.sensed(L, Ldot, tick)
        return feedback_excitation(L, Ldot, self.u_ff, self.kp, self.kd, self.L0, self.Ldot0, self.v_max)

    @staticmethod
    def _initial_channels(z_initial: np.ndarray | None, B: int) -> tuple[np.ndarray, np.ndarray]:
        """Pre-episode channel inputs: (value now, rate 0) for each channel."""
        z = np.zeros((B, 4)) if z_initial is None else np.asarray(z_initial, dtype=float).reshape(B, 4)
        zv = np.stack([z[:, 0], np.zeros(B)], axis=1)
        zs = np.stack([z[:, 2], np.zeros(B)], axis=1)
        return zv, zs

    def initial_excitation(self, L_initial: np.ndarray, z_initial: np.ndarray | None = None) -> np.ndarray:
        """Excitation acting at the ticks 0 … n − 1 (sensing (L_initial, 0) and channel inputs
        (θ(0), 0), (x(0), 0) before t = 0; ``z_initial`` (B, 4) the channel inputs at t = 0)."""
        L = self._check(L_initial, "L_initial")
        if not self.uses_channels:
            return self.excitation_for_future(L, np.zeros(self.shape))
        zv, zs = self._initial_channels(z_initial, self.n_sims)
        return self.excitation_from(L, np.zeros(self.shape), zv, zs)

    def reset(self, L_initial: np.ndarray, z_initial: np.ndarray | None = None) -> None:
        """Pre-fill the τ_fb line with (L_initial, L̇ = 0), the channel lines with (θ(0), 0) and
        (x(0), 0) from ``z_initial`` (B, 4) (needed when the channels are used), and the τ_trans
        line with the excitation those give. L_initial (B, M) m."""
        L = self._check(L_initial, "L_initial")
        if self.uses_channels and z_initial is None:
            raise ValueError("NeuralController.reset: the vestibular/visual channels need z_initial (B, 4)")
        self._sense.reset(np.stack([L, np.zeros(self.shape)]))
        zv, zs = self._initial_channels(z_initial, self.n_sims)
        self._ch_lines[0].reset(zv)
        self._ch_lines[1].reset(zs)
        self._trans.reset(self.initial_excitation(L, z_initial))
        self._noise_state[:] = 0.0
        self._ch_state[:] = 0.0
        self._tick = 0
        self._ready = True

    def step(self, L: np.ndarray, Ldot: np.ndarray, z: np.ndarray | None = None) -> np.ndarray:
        """Take the sensing of this tick (L m, L̇ m/s, each (B, M); channel inputs z (B, 4) =
        (θ, θ̇, x, ẋ) when the channels are used) and return the excitation (B, M) acting at this
        tick: u_ff + PD of the sensing n_fb + n_trans ticks ago (+ the channels' drive)."""
        if not self._ready:
            raise RuntimeError("NeuralController.step called before reset(L_initial)")
        L = self._check(L, "L")
        Ldot = self._check(Ldot, "Ldot")
        L, Ldot = self.sensed(L, Ldot, self._tick)
        zv = zs = None
        if self.uses_channels:
            if z is None:
                raise ValueError("NeuralController.step: the vestibular/visual channels need z (B, 4)")
            zv, zs = self.channel_inputs_sensed(z, self._tick)
            zv = self._ch_lines[0].push(zv)
            zs = self._ch_lines[1].push(zs)
        self._tick += 1
        delayed = self._sense.push(np.stack([L, Ldot]))
        if self.uses_channels:
            e = self.excitation_from(delayed[0], delayed[1], zv, zs)
        else:
            e = self.excitation_for_future(delayed[0], delayed[1])
        return self._trans.push(e)


class StreamingController:
    """A :class:`NeuralController` run as a stream, as the controller node runs it: the sensing of
    tick k (L, L̇ and, with channels, z = (θ, θ̇, x, ẋ)) gives the excitation acting at tick
    k + ``lead``, with lead = n_trans + the shortest sensory delay in use (n_fb, and n_vest /
    n_vis of the channels that have gains), so the plant never waits for a round trip.

    The excitation acting at tick j is e_{j − n_trans}, computed from the proprioceptive sensing of
    tick j − n_trans − n_fb and the channels' of j − n_trans − n_vest / n_vis (their noise drawn at
    their own ticks; before t = 0 the pre-fill values (L(0), 0), (θ(0), 0), (x(0), 0)): exactly the
    delay lines of :meth:`NeuralController.step`, so a stream reproduces a direct-mode episode::

        sc = StreamingController(ctrl)                 # ctrl: a NeuralController of one simulation
        for j, u in sc.start(L0, z0): send(j, u)       # ticks 0 … lead − 1
        j, u = sc.step(k, L_k, Ld_k, z_k)              # then every tick in order
    """

    def __init__(self, ctrl: NeuralController) -> None:
        if ctrl.n_sims != 1:
            raise ValueError("StreamingController: one simulation (n_sims = 1)")
        self.ctrl = ctrl
        use = ctrl.channel_use[0]
        self.channel_ticks = tuple(int(n) for n in ctrl.channel_ticks)
        delays = [ctrl.n_fb] + [n for n, u in zip(self.channel_ticks, use) if u]
        self.lead = ctrl.n_trans + min(delays)
        self.uses_channels = ctrl.uses_channels
        self._hist: dict[int, tuple] = {}
        self._initial: tuple | None = None
        self._next = 0

    def start(self, L_initial: np.ndarray, z_initial: np.ndarray | None = None) -> list[tuple[int, np.ndarray]]:
        """Begin an episode from the sensing at t = 0: the excitations of ticks 0 … lead − 1."""
        c = self.ctrl
        L = np.asarray(L_initial, dtype=float).reshape(1, c.n_muscles)
        if self.uses_channels and z_initial is None:
            raise ValueError("StreamingController.start: the vestibular/visual channels need z_initial (4,)")
        zv, zs = c._initial_channels(None if z_initial is None else np.asarray(z_initial, float).reshape(1, 4), 1)
        self._initial = (L, np.zeros_like(L), zv, zs)
        c._noise_state[:] = 0.0
        c._ch_state[:] = 0.0
        self._hist.clear()
        self._next = 0
        u0 = c.initial_excitation(L, None if z_initial is None else np.asarray(z_initial, float).reshape(1, 4))[0]
        return [(j, u0) for j in range(self.lead)]

    def _at(self, k: int, part: int):
        return self._initial[part] if k < 0 else self._hist[k][part]

    def step(self, k: int, L: np.ndarray, Ldot: np.ndarray, z: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """Take the sensing of tick k (ticks in order from 0) → (tick j = k + lead, excitation (M,))."""
        if self._initial is None:
            raise RuntimeError("StreamingController.step before start()")
        if k != self._next:
            raise ValueError(f"StreamingController: expected the sensing of tick {self._next}, got {k}")
        c = self.ctrl
        sL, sLd = c.sensed(np.asarray(L, float).reshape(1, -1), np.asarray(Ldot, float).reshape(1, -1), k)
        zv = zs = None
        if self.uses_channels:
            if z is None:
                raise ValueError("StreamingController.step: the vestibular/visual channels need z (4,)")
            zv, zs = c.channel_inputs_sensed(np.asarray(z, float).reshape(1, 4), k)
        self._hist[k] = (np.array(sL, copy=True), np.array(sLd, copy=True), zv, zs)
        self._next = k + 1
        j = k + self.lead
        m = j - c.n_trans
        p = m - c.n_fb
        if self.uses_channels:
            nv, ns = self.channel_ticks
            e = c.excitation_from(self._at(p, 0), self._at(p, 1), self._at(m - nv, 2), self._at(m - ns, 3))
        else:
            e = c.excitation_from(self._at(p, 0), self._at(p, 1))
        oldest = m - max((c.n_fb,) + self.channel_ticks) + 1   # no later tick needs older sensing
        for t in [t for t in self._hist if t < oldest]:
            del self._hist[t]
        return j, e[0]
