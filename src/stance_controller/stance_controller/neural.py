"""Delayed neural controller of the paper (Eq 5, 9–11): u = u_ff + PD on delayed muscle–tendon lengths.

Per simulation b and muscle i, at control tick k (t_k = k·period):

    e_k    = u_ff + kp·(L_k − L0)/L0 + kd·(L̇_k − L̇0)/V_max        (computed from the sensing of tick k)
    u_k    = e_{k − n_fb − n_trans}                                 (the excitation acting at tick k)

with n_fb = τ_fb/period and n_trans = τ_trans/period (``stance_sim.physics.timing.ticks``), the sensing
before t = 0 taken as (L_initial, L̇ = 0). Which sample acts when is the one rule of
:mod:`stance_controller.schedule` (the sensing passes its pathway's line, the computed excitation
the τ_trans line, so a gain change acts on sensing already in flight); one tick is the compiled
:func:`stance_controller.control_kernel.control_row`, the very function a compiled direct-mode
episode calls, so stepping this controller is that episode's loop seen tick by tick.
L, L0 in m; L̇, L̇0, V_max in m/s (V_max = vmax·l_o, vmax = 10 l_o/s; lengthening positive).
The excitation is clipped to the activation bounds [0.01, 1] (U_MIN, U_MAX; the activation model
clips the same way, OpenSim 3.3), so what the controller publishes is what acts.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from stance_sim.schema.controller_params import DEFAULT_DELAY

from . import control_kernel as ck
from .channels import channel_use, noise_parameters
from .feedback import U_MAX, U_MIN, sensory_parameters
from .schedule import DelaySchedule

__all__ = ["ChannelSetup", "PathwaySetup", "NeuralController", "StreamingController", "expand_pairs", "U_MIN", "U_MAX"]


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


@dataclass(frozen=True)
class ChannelSetup:
    """The vestibular/visual channels of a controller (:mod:`stance_controller.channels`):
    ``gains`` (B, 4, M) per-muscle gains, ``refs`` (B, 2) set points (θ_ref rad, x_ref m; None:
    0), ``delays`` (s, s) their sensory delays, ``noise`` ((NoiseChannel θ, θ̇), (NoiseChannel x,
    ẋ)) or None."""

    gains: np.ndarray
    refs: np.ndarray | None = None
    delays: tuple[float, float] = (0.0, 0.0)
    noise: tuple | None = None


@dataclass(frozen=True)
class PathwaySetup:
    """The force-feedback, integral and command-filter pathways of a controller (all off by
    default; docs: :mod:`stance_controller.control_kernel`): ``force_gains`` kf (B, M)
    dimensionless and ``F0`` (M,) N the muscles' nominal max isometric forces, sensed
    ``force_delay`` s earlier; ``integral_gains`` ki (B, M) 1/s bounded by ``integral_limit``
    (> 0, activation units); ``command_tau`` (s ≥ 0) the time constant of the low-pass on the
    computed excitation."""

    force_gains: np.ndarray | None = None
    F0: np.ndarray | None = None
    force_delay: float = DEFAULT_DELAY
    integral_gains: np.ndarray | None = None
    integral_limit: float = 0.2
    command_tau: float = 0.0


class NeuralController:
    """Batched controller of B simulations × M muscles (see module docstring for the law)."""

    def __init__(self, n_sims: int, n_muscles: int, period: float, tau_fb: float, tau_trans: float,
                 u_ff: np.ndarray, kp: np.ndarray, kd: np.ndarray, L0: np.ndarray,
                 v_max: np.ndarray, sensory_noise=None,
                 noise_seed: int | np.ndarray = 0, channels: ChannelSetup | None = None,
                 pathways: PathwaySetup | None = None) -> None:
        """period, tau_fb, tau_trans in s; u_ff, kp, kd, L0 (m) broadcastable to (B, M);
        v_max (M,) or (B, M) in m/s; the reference velocity L̇0 is 0 as in the paper
        (``set_params(Ldot0=…)`` changes it, m/s). ``sensory_noise``:
        (NoiseChannel on L as a fraction of L0, NoiseChannel on L̇ as a fraction of V_max) or None,
        keyed on (``noise_seed``, sensing tick, muscle) — the same draws as direct mode; one seed
        or one per simulation (B,). ``channels``: the vestibular/visual channels (None: none);
        ``pathways``: force feedback, integral, command filter (None: none)."""
        self.n_sims = int(n_sims)
        self.n_muscles = int(n_muscles)
        self.period = float(period)
        self.tau_fb = float(tau_fb)
        self.tau_trans = float(tau_trans)
        self.shape = (self.n_sims, self.n_muscles)
        B = self.n_sims
        ch = channels or ChannelSetup(np.zeros((B, 4, self.n_muscles)))
        cg = np.broadcast_to(np.asarray(ch.gains, dtype=float), (B, 4, self.n_muscles)).copy()
        if not np.all(np.isfinite(cg)):
            raise ValueError("NeuralController: channel_gains has non-finite values")
        self.channel_gains = cg
        self.channel_use = channel_use(cg)
        self.channel_refs = np.zeros((B, 2)) if ch.refs is None else \
            np.broadcast_to(np.asarray(ch.refs, dtype=float), (B, 2)).copy()
        self.schedule = DelaySchedule(self.period, self.tau_trans)
        self.schedule.register("proprioceptive", self.tau_fb)
        for c, name in enumerate(("vestibular", "visual")):
            self.schedule.register(name, ch.delays[c], used=bool(self.channel_use[:, c].any()))
        self._pathways(pathways or PathwaySetup())
        self.n_fb = self.schedule.ticks("proprioceptive")
        self.n_trans = self.schedule.n_trans
        self.channel_ticks = (self.schedule.ticks("vestibular"), self.schedule.ticks("visual"))
        self._cpar = np.zeros((2, 4)) if ch.noise is None else noise_parameters(ch.noise, self.period)
        self._spar = sensory_parameters(sensory_noise, self.period)
        self.noise_seeds = np.broadcast_to(np.asarray(noise_seed, dtype=np.int64), (self.n_sims,)).copy()
        self.v_max = self._arr(v_max, "v_max", positive=True)
        self.set_params(u_ff=u_ff, kp=kp, kd=kd, L0=L0, Ldot0=0.0)
        #: the compiled state (delay lines in direct mode, noise filters, pre-fill values)
        self.state = self.new_state()
        self._ready = False
        self._tick = 0

    def _pathways(self, pw: PathwaySetup) -> None:
        """Check and keep the three further pathways; register the force delay."""
        if not (np.isfinite(pw.integral_limit) and pw.integral_limit > 0):
            raise ValueError(f"NeuralController: integral_limit must be > 0, got {pw.integral_limit!r}")
        if not (np.isfinite(pw.command_tau) and pw.command_tau >= 0):
            raise ValueError(f"NeuralController: command_tau must be a number of seconds >= 0, got {pw.command_tau!r}")
        self.force_gains = self._arr(0.0 if pw.force_gains is None else pw.force_gains, "force_gains")
        self.integral_gains = self._arr(0.0 if pw.integral_gains is None else pw.integral_gains, "integral_gains")
        force_rows = (self.force_gains != 0).any(axis=1)
        if force_rows.any() and pw.F0 is None:
            raise ValueError("NeuralController: force feedback needs F0 (the muscles' nominal forces, N)")
        self.F0 = self._arr(1.0 if pw.F0 is None else pw.F0, "F0", positive=True)
        self.integral_limit = float(pw.integral_limit)
        self.command_tau = float(pw.command_tau)
        self.filter_gain = self.period / (self.command_tau + self.period)
        self.path_use = np.stack([force_rows, (self.integral_gains != 0).any(axis=1),
                                  np.full(self.n_sims, self.command_tau > 0)], axis=1).astype(np.int64)
        self.schedule.register("force", pw.force_delay, used=bool(force_rows.any()))

    @property
    def uses_force(self) -> bool:
        """True when some simulation has a non-zero force-feedback gain (it then needs F)."""
        return bool(self.path_use[:, 0].any())

    @property
    def total_delay_ticks(self) -> int:
        """n_fb + n_trans: ticks between a sensing and the excitation computed from it acting."""
        return self.schedule.total_ticks

    def new_state(self, stream: bool = False) -> ck.ControlState:
        """A fresh compiled state of this controller's schedule, direct mode or streamed
        (:mod:`stance_controller.schedule`)."""
        return ck.new_state(self.schedule.lines(self.n_sims, self.n_muscles, stream), self.n_sims, self.n_muscles)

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
        #: the compiled parameters (stance_controller.control_kernel.Law)
        self.law = ck.Law(self.u_ff, self.kp, self.kd, self.L0, self.Ldot0, self.v_max, self.channel_gains,
                          self.channel_refs, self.channel_use, self.noise_seeds, self._spar, self._cpar,
                          self.force_gains, self.F0, self.integral_gains, self.integral_limit, self.filter_gain,
                          self.path_use, self.period)

    @property
    def uses_channels(self) -> bool:
        """True when some simulation has a non-zero vestibular or visual gain."""
        return bool(self.channel_use.any())

    @property
    def noisy(self) -> bool:
        """True when sensory noise is on."""
        return bool(self._spar[0] > 0.0 or self._spar[3] > 0.0)

    def _check(self, x: np.ndarray, name: str) -> np.ndarray:
        a = np.asarray(x, dtype=float)
        if a.shape != self.shape:
            raise ValueError(f"NeuralController: {name} must have shape {self.shape}, got {a.shape}")
        return np.ascontiguousarray(a)

    def _inputs(self, z: np.ndarray | None, what: str) -> np.ndarray:
        """Channel inputs (B, 4) = (θ, θ̇, x, ẋ); zeros when no channel is used."""
        if not self.uses_channels:
            return np.zeros((self.n_sims, 4))
        if z is None:
            raise ValueError(f"NeuralController.{what}: the vestibular/visual channels need z ({self.n_sims}, 4)")
        z = np.ascontiguousarray(z, dtype=float)
        if z.shape != (self.n_sims, 4):
            raise ValueError(f"NeuralController: channel inputs must have shape ({self.n_sims}, 4), got {z.shape}")
        return z

    def _force(self, F: np.ndarray | None, what: str) -> np.ndarray:
        """Tendon forces (B, M) N; zeros when no force feedback is used."""
        if not self.uses_force:
            return np.zeros(self.shape)
        if F is None:
            raise ValueError(f"NeuralController.{what}: force feedback needs the tendon forces F ({self.n_sims}, "
                             f"{self.n_muscles}) N")
        return self._check(F, "F")

    @property
    def stateful(self) -> bool:
        """True when the integral or the command filter is on (the law then has a state)."""
        return bool(self.path_use[:, 1:].any())

    def excitation_for_future(self, L: np.ndarray, Ldot: np.ndarray, tick: int | None = None) -> np.ndarray:
        """Excitation (B, M) of the proprioceptive law on the sensing (L m, L̇ m/s) of tick k, as
        if it were the delayed sample (it acts at tick k + n_fb + n_trans). With sensory noise,
        pass ``tick`` = k (ticks in order); without it the call is stateless. Controllers with
        channels use :class:`StreamingController`."""
        if self.uses_channels or self.uses_force or self.stateful:
            raise ValueError("NeuralController.excitation_for_future: with channels, force feedback, the integral "
                             "or the command filter, use StreamingController")
        L = self._check(L, "L")
        Ldot = self._check(Ldot, "Ldot")
        z = np.zeros((self.n_sims, 4))
        if tick is not None and self.noisy:
            sample = np.empty((self.n_sims, 2 * self.n_muscles))
            ck.perceive_rows(self.law, self.state, int(tick), L, Ldot, z, sample, np.empty((self.n_sims, 4)))
            L, Ldot = sample[:, :self.n_muscles], sample[:, self.n_muscles:]
        out = np.empty(self.shape)
        ck.law_rows(self.law, self.state, np.ascontiguousarray(L), np.ascontiguousarray(Ldot), z, out)
        return out

    @staticmethod
    def _prefill_inputs(z_initial: np.ndarray | None, B: int) -> np.ndarray:
        """Pre-episode channel inputs (B, 4): (θ(0), 0, x(0), 0)."""
        z = np.zeros((B, 4)) if z_initial is None else np.asarray(z_initial, dtype=float).reshape(B, 4).copy()
        z[:, 1] = 0.0
        z[:, 3] = 0.0
        return z

    def initial_excitation(self, L_initial: np.ndarray, z_initial: np.ndarray | None = None) -> np.ndarray:
        """Excitation acting at the ticks 0 … n_trans − 1 (sensing (L_initial, 0) and channel inputs
        (θ(0), 0), (x(0), 0) before t = 0; ``z_initial`` (B, 4) the channel inputs at t = 0)."""
        L = self._check(L_initial, "L_initial")
        out = np.empty(self.shape)
        ck.law_rows(self.law, self.state, L, np.zeros(self.shape), self._prefill_inputs(z_initial, self.n_sims), out)
        return out

    def reset(self, L_initial: np.ndarray, z_initial: np.ndarray | None = None,
              F_initial: np.ndarray | None = None) -> None:
        """Pre-fill the τ_fb line with (L_initial, L̇ = 0), the channel lines with (θ(0), 0) and
        (x(0), 0) from ``z_initial`` (B, 4) (needed when the channels are used), the force line
        with ``F_initial`` (B, M) N (= F_ref; needed with force feedback), and the τ_trans line
        with the excitation those give. L_initial (B, M) m."""
        L = self._check(L_initial, "L_initial")
        z = self._inputs(z_initial, "reset")
        ck.prefill_rows(self.law, self.state, L, z, self._force(F_initial, "reset"), np.empty(self.shape))
        self._tick = 0
        self._ready = True

    def step(self, L: np.ndarray, Ldot: np.ndarray, z: np.ndarray | None = None,
             F: np.ndarray | None = None) -> np.ndarray:
        """Take the sensing of this tick (L m, L̇ m/s, each (B, M); channel inputs z (B, 4) =
        (θ, θ̇, x, ẋ) when the channels are used; tendon forces F (B, M) N with force feedback)
        and return the excitation (B, M) acting at this tick: u_ff + PD of the sensing n_fb +
        n_trans ticks ago (+ the channels' drive, the integral, the force term, filtered)."""
        if not self._ready:
            raise RuntimeError("NeuralController.step called before reset(L_initial)")
        L = self._check(L, "L")
        Ldot = self._check(Ldot, "Ldot")
        z = self._inputs(z, "step")
        out = np.empty(self.shape)
        ck.control_rows(self.law, self.state, self._tick, L, Ldot, z, self._force(F, "step"), out)
        self._tick += 1
        return out


class StreamingController:
    """A :class:`NeuralController` run as a stream, as the controller node runs it: the sensing of
    tick k (L, L̇ and, with channels, z = (θ, θ̇, x, ẋ)) gives the excitation acting at tick
    k + ``lead``, with lead = n_trans + the shortest sensory delay in use
    (:attr:`stance_controller.schedule.DelaySchedule.lead`), so the plant never waits for a round trip.

    It runs the controller's law on its own state, whose lines hold each pathway's delay minus that
    shortest one (the schedule's streamed lines); the excitations of the ticks before the first
    answer come from the pre-fill values. The rule of :mod:`stance_controller.schedule` is the
    same, so a stream reproduces a direct-mode episode::

        sc = StreamingController(ctrl)                 # ctrl: a NeuralController of one simulation
        for j, u in sc.start(L0, z0): send(j, u)       # ticks 0 … lead − 1
        j, u = sc.step(k, L_k, Ld_k, z_k)              # then every tick in order
    """

    def __init__(self, ctrl: NeuralController) -> None:
        if ctrl.n_sims != 1:
            raise ValueError("StreamingController: one simulation (n_sims = 1)")
        self.ctrl = ctrl
        self.schedule = ctrl.schedule
        self.lead = self.schedule.lead
        self.uses_channels = ctrl.uses_channels
        self.state = ctrl.new_state(stream=True)
        self._started = False
        self._next = 0

    def _row(self, x, width: int, name: str) -> np.ndarray:
        a = np.ascontiguousarray(x, dtype=float).reshape(1, -1)
        if a.shape[1] != width:
            raise ValueError(f"StreamingController: {name} must have {width} values, got {a.shape[1]}")
        return a

    def _z(self, z, what: str) -> np.ndarray:
        if not self.uses_channels:
            return np.zeros((1, 4))
        if z is None:
            raise ValueError(f"StreamingController.{what}: the vestibular/visual channels need z (4,)")
        return self._row(z, 4, "z")

    def _F(self, F, what: str) -> np.ndarray:
        if not self.ctrl.uses_force:
            return np.zeros((1, self.ctrl.n_muscles))
        if F is None:
            raise ValueError(f"StreamingController.{what}: force feedback needs the tendon forces F (M,) N")
        return self._row(F, self.ctrl.n_muscles, "F")

    def start(self, L_initial: np.ndarray, z_initial: np.ndarray | None = None,
              F_initial: np.ndarray | None = None) -> list[tuple[int, np.ndarray]]:
        """Begin an episode from the sensing at t = 0 (MT lengths, channel inputs, tendon forces):
        the excitations of ticks 0 … lead − 1."""
        M = self.ctrl.n_muscles
        L = self._row(L_initial, M, "L_initial")
        z = self._z(z_initial, "start")
        e0 = np.empty((1, M))
        law = self.ctrl.law
        ck.prefill_rows(law, self.state, L, z, self._F(F_initial, "start"), e0)
        out = [(j, e0[0]) for j in range(self.schedule.n_trans)]
        for m in range(self.schedule.sensory_lead):
            u = np.empty(M)
            ck.pretick_row(law, self.state, 0, u)
            out.append((self.schedule.n_trans + m, u))
        self._started = True
        self._next = 0
        return out

    def step(self, k: int, L: np.ndarray, Ldot: np.ndarray, z: np.ndarray | None = None,
             F: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """Take the sensing of tick k (ticks in order from 0; a later tick skips the missing ones,
        and the stream then no longer matches direct mode) → (tick k + lead, excitation (M,))."""
        if not self._started:
            raise RuntimeError("StreamingController.step before start()")
        if k < self._next:
            raise ValueError(f"StreamingController: expected the sensing of tick {self._next} or later, got {k}")
        M = self.ctrl.n_muscles
        out = np.empty((1, M))
        ck.control_rows(self.ctrl.law, self.state, int(k), self._row(L, M, "L"), self._row(Ldot, M, "Ldot"),
                        self._z(z, "step"), self._F(F, "step"), out)
        self._next = k + 1
        return k + self.lead, out[0]
