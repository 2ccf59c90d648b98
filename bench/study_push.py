"""Largest horizontal push each preset survives, forwards and backwards, by bisection; push responses.

Usage: .venv/bin/python bench/study_push.py [--presets default opt_uff3p44_seed1 ...]
           [--body torso] [--start 2] [--push-duration 0.1] [--duration 10] [--steps 8]
           [--hi 800] [--out docs/figures/push_bisect.json] [--figure docs/figures/push_response.png]

Every episode is deterministic (no noise): the preset from its initial posture, one push of
constant force F (N, + anterior) on ``--body`` from ``--start`` for ``--push-duration`` s, run for
``--duration`` s. Per step of the bisection one batch holds every preset pushed forwards and
backwards (rows = pushes). "Survives" = no failure event (heel/toe contact lost, CoM too low)
before the episode ends. The search keeps [lo survived, hi fell] per preset and direction,
starting from [0, --hi] (hi is doubled until it falls) and halving ``--steps`` times.

Response measures (CoM x from the 1 kHz trace, against the same preset's unpushed run x_q):
* peak CoM excursion: max over t ≥ start of (x − x_q)·sign(F) (m, in the push direction);
* quiet-stance range R_q: max − min of x_q over [start, duration];
* recovery time: from the push onset to the last time |x − x_q| > 2·R_q ("within twice the
  quiet-stance range" after it, to the episode end); None when that final stay lasts less
  than RECOVERY_HOLD_S (1 s: an oscillation passing through the band is not a recovery) or the
  episode fell.
Finished steps and responses go to ``--out`` (rerun to resume). Prints the table and the
figure path last.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from study_common import REPO, Checkpoint, preset_spec  # noqa: E402

from stance_controller.episode import EpisodeConfig, EpisodeSpec, run_episodes  # noqa: E402
from stance_sim.physics.model import load_model  # noqa: E402

DEFAULT_PRESETS = ("default", "opt_uff3p44_seed1", "opt_uff6p00_seed1_g56c15")
DIRECTIONS = (("forward", 1.0), ("backward", -1.0))
RESPONSE_FRACTIONS = (0.5, 1.0)       # of the largest survived push, plus the smallest fall found
TRACE_STEP = 20                       # ticks between stored response samples (50 Hz)
RECOVERY_HOLD_S = 1.0                 # the final stay within 2·R_q must last this long (s)


def stacked_spec(model, presets: list[str]) -> tuple[EpisodeSpec, tuple[float, float]]:
    """One row per preset, and their common (τ_fb, τ_trans) (s)."""
    specs = [preset_spec(model, p, 1) for p in presets]
    taus = {(p.tau_fb, p.tau_trans) for _, p in specs}
    if len(taus) != 1:
        raise ValueError(f"presets {presets} have different delays {taus}; run them separately")
    fields = ("initial_posture", "objective_posture", "initial_activation", "u_ff", "kp", "kd")
    return EpisodeSpec(**{f: np.concatenate([getattr(s, f) for s, _ in specs]) for f in fields}), taus.pop()


def response(com_x: np.ndarray, quiet_x: np.ndarray, force: float, t_fail: float, args, period: float) -> dict:
    """Peak excursion (m), R_q (m), recovery time (s or None) of one pushed run (see module)."""
    k0 = int(round(args.start / period))
    n = min(com_x.size, quiet_x.size)
    d = (com_x[:n] - quiet_x[:n])[k0:]
    rq = float(np.ptp(quiet_x[k0:]))
    fell = t_fail < args.duration
    d_ok = d[np.isfinite(d)]
    out = {"fell": bool(fell), "t_fail": float(t_fail), "quiet_range_m": rq,
           "peak_excursion_m": float(np.max(d_ok * np.sign(force))) if d_ok.size else None,
           "peak_abs_deviation_m": float(np.max(np.abs(d_ok))) if d_ok.size else None,
           "recovery_s": None}
    if not fell:
        outside = np.nonzero(np.abs(d) > 2.0 * rq)[0]
        last = outside[-1] + 1 if outside.size else 0          # first tick of the final stay inside
        if (d.size - last) * period >= RECOVERY_HOLD_S:
            out["recovery_s"] = float(last * period)
    return out


def run_pushes(model, spec: EpisodeSpec, taus, rows: list[tuple[int, float]], args):
    """Run rows (preset row index, force N) in one batch → (EpisodeResult, CoM x trace (B, K+1))."""
    sub = spec.subset([i for i, _ in rows])
    cfg = EpisodeConfig(duration=args.duration, tau_fb=taus[0], tau_trans=taus[1])
    pushes = [[(args.body, float(f), args.start, args.push_duration)] if f != 0 else [] for _, f in rows]
    r = run_episodes(model, sub, cfg, nthread=args.threads, pushes=pushes, trace=True)
    return r, r.extra["trace"][:, :, 0], cfg.control_period


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--presets", nargs="+", default=list(DEFAULT_PRESETS))
    ap.add_argument("--body", default="torso", choices=("torso", "pelvis"))
    ap.add_argument("--start", type=float, default=2.0, help="push onset (s)")
    ap.add_argument("--push-duration", type=float, default=0.1, help="push length (s)")
    ap.add_argument("--duration", type=float, default=10.0, help="episode length (s)")
    ap.add_argument("--steps", type=int, default=8, help="bisection halvings")
    ap.add_argument("--hi", type=float, default=800.0, help="first upper bracket (N)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(REPO / "docs" / "figures" / "push_bisect.json"))
    ap.add_argument("--figure", default=str(REPO / "docs" / "figures" / "push_response.png"))
    args = ap.parse_args(argv)
    if not (0 <= args.start and args.start + args.push_duration < args.duration and args.push_duration > 0):
        ap.error("the push must start >= 0 and end before the episode does")
    meta = {k: getattr(args, k) for k in ("body", "start", "push_duration", "duration", "steps", "hi")}
    meta["recovery_hold_s"] = RECOVERY_HOLD_S
    ck = Checkpoint(args.out, meta)
    model = load_model()
    spec, taus = stacked_spec(model, args.presets)
    P = args.presets
    t_all = time.perf_counter()

    # quiet runs (kept in memory only: cheap and needed for every measure)
    t0 = time.perf_counter()
    rq, quiet, period = run_pushes(model, spec, taus, [(i, 0.0) for i in range(len(P))], args)
    for i, p in enumerate(P):
        if rq.t_fail[i] < args.duration:
            raise RuntimeError(f"{p}: falls without a push at {rq.t_fail[i]:.2f} s ({rq.fail_reason[i]})")
    print(f"quiet runs: {time.perf_counter() - t0:.1f} s wall", flush=True)

    # brackets
    br = {f"{p}|{d}": {"lo": 0.0, "hi": args.hi, "hi_checked": False, "halvings": 0}
          for p in P for d, _ in DIRECTIONS}
    step = 0
    while not all(b["hi_checked"] and b["halvings"] >= args.steps for b in br.values()):
        if step > args.steps + 12:
            raise RuntimeError(f"no fall found up to {max(b['hi'] for b in br.values()):.0f} N")
        key = f"step{step}"
        names = [nm for nm, b in br.items() if not (b["hi_checked"] and b["halvings"] >= args.steps)]
        if key not in ck:
            rows = []
            for nm in names:
                b, (p, d) = br[nm], nm.split("|")
                f = b["hi"] if not b["hi_checked"] else 0.5 * (b["lo"] + b["hi"])
                rows.append((P.index(p), dict(DIRECTIONS)[d] * f))
            t0 = time.perf_counter()
            r, cx, _ = run_pushes(model, spec, taus, rows, args)
            cell = {nm: {"force_N": f, **response(cx[j], quiet[i], f, float(r.t_fail[j]), args, period),
                         "fail_reason": r.fail_reason[j]} for j, ((i, f), nm) in enumerate(zip(rows, names))}
            cell["wall_s"] = time.perf_counter() - t0
            ck.put(key, cell)
        cell = ck[key]
        for nm in names:                      # replayed from the file on a resumed run
            b, c = br[nm], cell[nm]
            f = abs(c["force_N"])
            if not b["hi_checked"]:
                if c["fell"]:
                    b["hi_checked"] = True
                else:                         # the bracket top stood: it becomes lo, the top doubles
                    b["lo"], b["hi"] = f, 2.0 * f
            else:
                b["halvings"] += 1
                b["hi" if c["fell"] else "lo"] = f
        print(f"step {step}: " + "; ".join(
            f"{nm} {cell[nm]['force_N']:+.1f} N {'fell' if cell[nm]['fell'] else 'stood'}" for nm in names)
            + f"  [{cell['wall_s']:.1f} s wall]", flush=True)
        step += 1

    # responses at fractions of the largest survived push and at the smallest fall found
    rkey = "responses"
    if rkey not in ck:
        rows, labels = [], []
        for i, p in enumerate(P):
            for d, s in DIRECTIONS:
                b = br[f"{p}|{d}"]
                for fr in RESPONSE_FRACTIONS:
                    rows.append((i, s * fr * b["lo"]))
                    labels.append((p, d, f"{fr:g}×max"))
                rows.append((i, s * b["hi"]))
                labels.append((p, d, "smallest fall"))
        t0 = time.perf_counter()
        r, cx, _ = run_pushes(model, spec, taus, rows, args)
        res = []
        for j, ((i, f), (p, d, lab)) in enumerate(zip(rows, labels)):
            m = response(cx[j], quiet[i], f, float(r.t_fail[j]), args, period)
            tr = cx[j, ::TRACE_STEP]
            res.append({"preset": p, "direction": d, "label": lab, "force_N": f, **m,
                        "fail_reason": r.fail_reason[j],
                        "com_x_um": [None if not np.isfinite(v) else int(round(1e6 * v)) for v in tr]})
        quiet_tr = {p: [int(round(1e6 * v)) for v in quiet[i, ::TRACE_STEP]] for i, p in enumerate(P)}
        ck.put(rkey, {"rows": res, "quiet_com_x_um": quiet_tr, "trace_dt_s": TRACE_STEP * period,
                      "wall_s": time.perf_counter() - t0})
    resp = ck[rkey]

    table = tables_markdown(br, resp, args)
    print("\n" + table)
    ck.put("brackets", br)
    ck.put("summary", {"command": " ".join(["bench/study_push.py", *(argv if argv is not None else sys.argv[1:])]),
                       "figure": pathlib.Path(args.figure).name, "table_markdown": table})
    print(f"\nwall {time.perf_counter() - t_all:.0f} s this run; load {os.getloadavg()[0]:.1f}")
    draw(resp, P, args)
    print(f"figure: {args.figure}")
    return 0


def tables_markdown(br: dict, resp: dict, args) -> str:
    """The bisection table and the response table (markdown)."""
    L = [f"{args.push_duration * 1e3:.0f} ms push on the {args.body} at t = {args.start:g} s, {args.duration:g} s "
         f"episodes, no noise; bracket after {args.steps} halvings (N, + anterior push = forward).", "",
         "| preset | direction | largest survived (N) | smallest fall (N) | impulse survived (N·s) |",
         "|---|---|---|---|---|"]
    for nm, b in br.items():
        p, d = nm.split("|")
        L.append(f"| {p} | {d} | {b['lo']:.1f} | {b['hi']:.1f} | {b['lo'] * args.push_duration:.2f} |")
    L += ["", "| preset | direction | push | F (N) | fell | peak CoM excursion (mm) | R_q (mm) | recovery (s) |",
          "|---|---|---|---|---|---|---|---|"]
    for row in resp["rows"]:
        pe = "—" if row["peak_excursion_m"] is None else f"{1e3 * row['peak_excursion_m']:.1f}"
        rec = "—" if row["recovery_s"] is None else f"{row['recovery_s']:.2f}"
        fell = f"yes, {row['t_fail']:.2f} s ({row.get('fail_reason', '')})" if row["fell"] else "no"
        L.append(f"| {row['preset']} | {row['direction']} | {row['label']} | {row['force_N']:+.1f} | {fell} | {pe} | "
                 f"{1e3 * row['quiet_range_m']:.2f} | {rec} |")
    return "\n".join(L) + "\n"


def draw(resp: dict, presets: list[str], args) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dt = resp["trace_dt_s"]
    fig, axes = plt.subplots(len(presets), 2, figsize=(12, 3.0 * len(presets)), squeeze=False, sharex=True)
    styles = {"0.5×max": ("tab:blue", "-"), "1×max": ("tab:green", "-"), "smallest fall": ("tab:red", "--")}
    for i, p in enumerate(presets):
        q = np.array(resp["quiet_com_x_um"][p], dtype=float) * 1e-3
        t = np.arange(q.size) * dt
        for j, (d, _) in enumerate(DIRECTIONS):
            ax = axes[i, j]
            ax.plot(t, q, color="0.5", lw=1, label="no push")
            for row in resp["rows"]:
                if row["preset"] != p or row["direction"] != d:
                    continue
                x = np.array([np.nan if v is None else v for v in row["com_x_um"]], dtype=float) * 1e-3
                c, ls = styles.get(row["label"], ("k", "-"))
                tx = np.arange(x.size) * dt
                if row["fell"]:
                    x = np.where(tx <= row["t_fail"], x, np.nan)
                ax.plot(tx, x, color=c, ls=ls, lw=1.2,
                        label=f"{row['label']}: {row['force_N']:+.0f} N" + (" (fell)" if row["fell"] else ""))
            ax.axvspan(args.start, args.start + args.push_duration, color="orange", alpha=0.3)
            ax.set_title(f"{p}, {d} push on the {args.body}", fontsize=9)
            ax.set_ylabel("CoM x (mm, + anterior)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="best")
            lim = np.nanmax(np.abs(q - np.nanmean(q))) + 1.0
            ax.set_ylim(np.nanmean(q) - max(60.0, 8 * lim), np.nanmean(q) + max(60.0, 8 * lim))
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(f"CoM AP response to a {args.push_duration * 1e3:.0f} ms push at t = {args.start:g} s "
                 "(largest survived from the bisection)", fontsize=10)
    fig.tight_layout()
    path = pathlib.Path(args.figure)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
