"""A whole direct-mode episode of one simulation as compiled code: controller, delays, plant, J.

Per control tick k of simulation b (the order of :func:`stance_controller.episode.run_episodes`):

  1. sensing s_k = (L, L̇) of the 70 tendons at the current state, plus the sensory noise of tick
     k (:func:`sensed_row`: L + sd_L·L0·n, L̇ + sd_L̇·V_max·n, keyed on (seed, k, muscle));
  2. the τ_fb line (n_fb ticks, pre-filled with (L_initial, 0)) gives the delayed sensing; with
     vestibular/visual gains, the channel inputs (θ, θ̇) and (x, ẋ) of tick k (plus their noise)
     pass their own lines (pre-filled with (θ(0), 0), (x(0), 0)) and add their drive in step 3;
  3. :func:`stance_controller.feedback.feedback_row` turns it into an excitation, which enters the
     τ_trans line (n_trans ticks, pre-filled with the excitation of (L_initial, 0));
  4. the excitation leaving that line acts over the tick: :func:`stance_sim.tick.plant_tick`;
  5. Eq 18: J_stability += Σ_n |q_n − q_n(0)|·period while the simulation was standing during the
     tick; the activation is summed over the Eq 15 window (ticks ``k_window`` = [k0, k1] of the
     state after the tick).

The episode ends after ``n_ticks`` ticks, or when the simulation freezes (a failure with
freezing on, or divergence). With a ``trace`` array (B, n_ticks + 1, 2) it also records the CoM
and CoP x (m, + anterior) after every tick (index 0 = the reset state), for perturbation metrics. Nothing returns to Python between ticks, and one simulation's
numbers do not depend on any other's: :func:`run_rows` spreads simulations over threads.
"""
from __future__ import annotations

import concurrent.futures

import numpy as np

from stance_sim import sensors, tick
from stance_sim.kernels import jit, stability_increment
from stance_sim.noise import STREAM_VESTIBULAR, STREAM_VISUAL

from .channels import channel_use
from .feedback import channel_drive_row, feedback_row, feedback_row_drive, sensed_channel, sensed_row, sensory_parameters


@jit
def stability_increments(q, q0, period, standing, j_stab):
    """:func:`stability_increment` added to j_stab (B,) for the rows that were standing (B,)."""
    for b in range(q.shape[0]):
        if standing[b]:
            j_stab[b] += stability_increment(q[b], q0[b], period)


@jit
def _cop_x(sph, b):
    fz = 0.0
    my = 0.0
    for s in range(sph.shape[1]):
        fz += sph[b, s, 2]
        my += sph[b, s, 5] * sph[b, s, 0] - sph[b, s, 3] * sph[b, s, 2]
    return -my / fz if fz > 0.0 else np.nan


@jit
def _channel_inputs(addr, spec_i, spec_f, row, zv, zs):
    """Vestibular (θ, θ̇) and visual (x, ẋ) inputs of the current state (stance_sim.sensors)."""
    sensors.channels_row(addr, spec_i, spec_f, 0.0, row)
    th, thd = sensors.vestibular_inputs(row[0:4], row[4:7])
    zv[0] = th
    zv[1] = thd
    zs[0] = row[10]
    zs[1] = row[13]


@jit
def _delayed2(ring, n, head, z, out):
    """Push z (2,) into a ring of n ticks and write the value n ticks old (n = 0: z) into out."""
    if n > 0:
        out[0] = ring[head, 0]
        out[1] = ring[head, 1]
        ring[head, 0] = z[0]
        ring[head, 1] = z[1]
        return (head + 1) % n
    out[0] = z[0]
    out[1] = z[1]
    return head


@jit
def episode_row(b, m_ptr, d_ptr, addr, layout, act, exc, fib, ft, sph, wr, status, steps, push, ground, motor,
                u_ff, kp, kd, L0, Ldot0, v_max, n_fb, n_trans, n_ticks, period, k_window, seed, spar,
                j_stab, act_sum, n_window, final_q, trace, cg, crefs, cuse, cdel, cpar, spec_i, spec_f):
    """Run simulation b's episode (see module docstring); writes j_stab[b], act_sum[b],
    n_window[b], final_q[b] (7 joint angles, rad) and, when trace has ticks, trace[b].

    Vestibular/visual channels (:mod:`stance_controller.channels`): per-muscle gains cg (4, M),
    set points crefs (θ_ref, x_ref), flags cuse (2,), delays cdel (2,) ticks, noise cpar (2, 4);
    with both flags 0 the episode is the proprioceptive one bit for bit."""
    tendon_ids = layout[0]
    qv_adr = layout[21]
    idim = layout[5]
    views = tick._views(addr, idim)
    qpos = views[0]
    ten_length = views[5]
    ten_velocity = views[6]
    M = tendon_ids.shape[0]
    nj = final_q.shape[1]
    L = np.empty(M)
    Ld = np.zeros(M)
    for j in range(M):
        L[j] = ten_length[tendon_ids[j]]
    q0 = np.empty(nj)
    qn = np.empty(nj)
    sstate = np.zeros((2, M))
    sL = np.empty(M)
    sLd = np.empty(M)
    subtree_com = views[9]
    tracing = trace.shape[1] > 0
    if tracing:
        trace[b, 0, 0] = subtree_com[0]
        trace[b, 0, 1] = _cop_x(sph, b)
    for c in range(nj):
        q0[c] = qpos[qv_adr[0, c]]
    # vestibular/visual channels: inputs now, their lines pre-filled with (value now, rate 0)
    ms = cuse[0] != 0 or cuse[1] != 0
    crow = np.zeros(sensors.WIDTH)
    zv = np.zeros(2)
    zs = np.zeros(2)
    nzv = np.empty(2)
    nzs = np.empty(2)
    dzv = np.empty(2)
    dzs = np.empty(2)
    cstate = np.zeros((2, 2))
    drive = np.zeros(M)
    ring_v = np.zeros((max(cdel[0], 1), 2))
    ring_x = np.zeros((max(cdel[1], 1), 2))
    hv = 0
    hx = 0
    if ms:
        _channel_inputs(addr, spec_i, spec_f, crow, zv, zs)
        zv[1] = 0.0
        zs[1] = 0.0
        for i in range(ring_v.shape[0]):
            ring_v[i, 0] = zv[0]
        for i in range(ring_x.shape[0]):
            ring_x[i, 0] = zs[0]
    # delay lines, pre-filled with the sensing (L_initial, 0) and the excitation it gives
    e0 = np.empty(M)
    if ms:
        channel_drive_row(cg, zv, zs, crefs, cuse, drive)
        feedback_row_drive(L, Ld, u_ff, kp, kd, L0, Ldot0, v_max, drive, e0)
    else:
        feedback_row(L, Ld, u_ff, kp, kd, L0, Ldot0, v_max, e0)
    ring_s = np.empty((max(n_fb, 1), 2, M))
    ring_t = np.empty((max(n_trans, 1), M))
    for i in range(ring_s.shape[0]):
        for j in range(M):
            ring_s[i, 0, j] = L[j]
            ring_s[i, 1, j] = 0.0
    for i in range(ring_t.shape[0]):
        for j in range(M):
            ring_t[i, j] = e0[j]
    hs = 0
    ht = 0
    e = np.empty(M)
    js = 0.0
    n_win = 0
    noisy = spar[0] > 0.0 or spar[3] > 0.0
    for k in range(n_ticks):
        for j in range(M):
            L[j] = ten_length[tendon_ids[j]]
            Ld[j] = ten_velocity[tendon_ids[j]]
        # the sensing of tick k as perceived (without noise: the sensing itself, no copy)
        if noisy:
            sensed_row(L, Ld, L0, v_max, seed, k, spar, sstate, sL, sLd)
            cur_L = sL
            cur_Ld = sLd
        else:
            cur_L = L
            cur_Ld = Ld
        # the τ_fb line: the feedback reads the slot of tick k − n_fb in place, then tick k fills it
        if n_fb > 0:
            dL = ring_s[hs, 0]
            dLd = ring_s[hs, 1]
        else:
            dL = cur_L
            dLd = cur_Ld
        if ms:
            _channel_inputs(addr, spec_i, spec_f, crow, zv, zs)
            sensed_channel(zv, seed, k, STREAM_VESTIBULAR, cpar[0], cstate[0], nzv)
            sensed_channel(zs, seed, k, STREAM_VISUAL, cpar[1], cstate[1], nzs)
            hv = _delayed2(ring_v, cdel[0], hv, nzv, dzv)
            hx = _delayed2(ring_x, cdel[1], hx, nzs, dzs)
            channel_drive_row(cg, dzv, dzs, crefs, cuse, drive)
            feedback_row_drive(dL, dLd, u_ff, kp, kd, L0, Ldot0, v_max, drive, e)
        else:
            feedback_row(dL, dLd, u_ff, kp, kd, L0, Ldot0, v_max, e)
        if n_fb > 0:
            for j in range(M):
                ring_s[hs, 0, j] = cur_L[j]
                ring_s[hs, 1, j] = cur_Ld[j]
            hs = (hs + 1) % n_fb
        # the τ_trans line: the excitation of tick k − n_trans acts (read in place), then e_k is stored
        standing = status[b, 0] == 0
        if n_trans > 0:
            alive = tick.plant_tick(b, m_ptr, d_ptr, addr, layout, act, exc, fib, ft, sph, wr, status, steps,
                                    ring_t[ht], push, ground, motor)
            for j in range(M):
                ring_t[ht, j] = e[j]
            ht = (ht + 1) % n_trans
        else:
            alive = tick.plant_tick(b, m_ptr, d_ptr, addr, layout, act, exc, fib, ft, sph, wr, status, steps, e,
                                    push, ground, motor)
        if tracing:
            trace[b, k + 1, 0] = subtree_com[0]
            trace[b, k + 1, 1] = _cop_x(sph, b)
        if standing:
            for c in range(nj):
                qn[c] = qpos[qv_adr[0, c]]
            js += stability_increment(qn, q0, period)
        if k_window[0] <= k + 1 <= k_window[1]:
            for j in range(M):
                act_sum[b, j] += act[b, j]
            n_win += 1
        if not alive:
            if tracing:
                for kk in range(k + 2, trace.shape[1]):
                    trace[b, kk, 0] = np.nan
                    trace[b, kk, 1] = np.nan
            break
    j_stab[b] = js
    n_window[b] = n_win
    for c in range(nj):
        final_q[b, c] = qpos[qv_adr[0, c]]


def run_rows(plant, u_ff, kp, kd, L0, Ldot0, n_fb: int, n_trans: int, n_ticks: int,
             k_window: tuple[int, int], nthread: int | None = None, sensory_noise=None, noise_seed=0,
             trace: bool = False, channel_gains=None, channel_refs=None, channel_ticks=(0, 0),
             channel_noise=None) -> dict[str, np.ndarray]:
    """Run the episode of every simulation of a freshly reset ``plant`` (B rows of the (B, M)
    controller arrays), on ``nthread`` threads (None → the plant's). ``sensory_noise`` =
    (NoiseChannel on L as a fraction of L0, NoiseChannel on L̇ as a fraction of V_max) or None.
    Vestibular/visual channels (:mod:`stance_controller.channels`): ``channel_gains`` (B, 4, M)
    per-muscle gains (None: none), ``channel_refs`` (B, 2) set points (θ_ref rad, x_ref m),
    ``channel_ticks`` their two sensory delays in ticks, ``channel_noise`` the (2, 4) array of
    :func:`stance_controller.channels.noise_parameters` (None: no noise); a row whose channel
    gains are all zero does not use that channel.
    Returns j_stab (B,) rad·s, act_sum (B, M), n_window (B,), final_q (B, 7) rad and, with
    ``trace``, trace (B, n_ticks + 1, 2) (CoM x, CoP x, m); the plant's state arrays hold the end
    state (status: failure flags, codes and steps)."""
    B = plant.n_sims
    M = plant.n_muscles
    out = {"j_stab": np.zeros(B), "act_sum": np.zeros((B, M)), "n_window": np.zeros(B, dtype=np.int64),
           "final_q": np.zeros((B, 7)), "trace": np.zeros((B, n_ticks + 1 if trace else 0, 2))}
    spar = sensory_parameters(sensory_noise, plant.control_period)
    seeds = np.broadcast_to(np.asarray(noise_seed, dtype=np.int64), (B,))   # one per simulation
    layout = plant.layout_cached
    f64 = lambda a: np.ascontiguousarray(np.broadcast_to(a, (B, M)), dtype=float)  # noqa: E731
    u_ff, kp, kd, L0, Ldot0 = (f64(a) for a in (u_ff, kp, kd, L0, Ldot0))
    vmax = np.ascontiguousarray(plant.vmax_mps, dtype=float)
    kw = np.array(k_window, dtype=np.int64)
    state = plant.state_arrays()
    if channel_gains is None:
        cg = np.zeros((B, 4, M))
    else:
        cg = np.ascontiguousarray(np.broadcast_to(np.asarray(channel_gains, dtype=float), (B, 4, M)))
    cuse = channel_use(cg)
    crefs = np.zeros((B, 2)) if channel_refs is None else \
        np.ascontiguousarray(np.broadcast_to(np.asarray(channel_refs, dtype=float), (B, 2)))
    cdel = np.array([int(channel_ticks[0]), int(channel_ticks[1])], dtype=np.int64)
    cpar = np.zeros((2, 4)) if channel_noise is None else np.ascontiguousarray(channel_noise, dtype=float)
    spec_i, spec_f = plant.sensor_spec

    def one(b: int) -> None:
        episode_row(b, plant._mptr, int(plant._dptrs[b]), plant._addrs[b], layout, *state, plant.push, plant.ground,
                    plant.motor, u_ff[b], kp[b], kd[b], L0[b], Ldot0[b], vmax, int(n_fb), int(n_trans), int(n_ticks),
                    float(plant.control_period), kw, seeds[b], spar, out["j_stab"], out["act_sum"],
                    out["n_window"], out["final_q"], out["trace"], cg[b], crefs[b], cuse[b], cdel, cpar,
                    spec_i, spec_f)

    n = plant.nthread if nthread is None else max(1, int(nthread))
    if n <= 1 or B == 1:
        for b in range(B):
            one(b)
    else:
        with concurrent.futures.ThreadPoolExecutor(min(n, B), thread_name_prefix="stance-episode") as pool:
            for f in [pool.submit(one, b) for b in range(B)]:
                f.result()
    return out
