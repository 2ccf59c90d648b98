"""Which channel a multisensory design needs: each preset with both channels, without its visual
gains and without its vestibular gains, over 120 s in direct mode (no noise).

Usage: .venv/bin/python bench/ablate_channels.py [PRESET ...]
       (default opt_joint_ms0p6_seed1 opt_joint_ms0p2_seed1)

A design found with both channels is tested with one removed, not redesigned for one: a fall
says the design relies on that channel, not that one channel alone could not stand.
"""
from __future__ import annotations

import os
import sys
import time

from stance_controller.episode import EpisodeConfig, EpisodeSpec, preset_episode, run_episodes
from stance_sim.physics.model import load_model
from stance_sim.schema.preset import load_preset, resolve_preset

N = 18   # gains per channel: vestibular [0:18], visual [18:36]


def main(argv=None) -> int:
    names = (argv if argv is not None else sys.argv[1:]) or ["opt_joint_ms0p6_seed1", "opt_joint_ms0p2_seed1"]
    model = load_model()
    t0 = time.perf_counter()
    print(f"load {os.getloadavg()[0]:.2f}")
    for name in names:
        p = load_preset(resolve_preset(name), pair_names=list(model.pair_names))
        spec, fields = preset_episode(model, p, 3)
        if spec.channel_gains is None:
            raise SystemExit(f"{name}: no vestibular/visual gains to remove")
        g = spec.channel_gains.copy()
        g[1, N:] = 0.0
        g[2, :N] = 0.0
        r = run_episodes(model, EpisodeSpec(**{**spec.__dict__, "channel_gains": g}),
                         EpisodeConfig(duration=120.0, **fields), nthread=2)
        for label, t, why, js in zip(("both", "vestibular only", "visual only"), r.t_fail, r.fail_reason,
                                     r.j_stability):
            print(f"{name}: {label:16s} T_fail {t:7.2f} s {why or 'stood':12s} J_stability {js:.2f} rad·s")
    print(f"wall {time.perf_counter() - t0:.1f} s, load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
