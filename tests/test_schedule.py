"""The controller's delay schedule: one rule for every pathway, its compiled lines, the lead."""
from __future__ import annotations

import numpy as np
import pytest

from stance_controller.schedule import (FORCE, PROPRIOCEPTIVE, TRANSMISSION, VESTIBULAR, VISUAL, DelaySchedule,
                                        line_exchange, line_fill)


def _schedule(fb=0.04, vest=0.05, vis=0.1, used=(True, False), trans=0.04):
    s = DelaySchedule(0.001, trans)
    s.register("proprioceptive", fb)
    s.register("vestibular", vest, used=used[0])
    s.register("visual", vis, used=used[1])
    return s


def test_zero_tick_line_is_a_pass_through():
    lines = _schedule(fb=0.0).lines(1, 3)
    assert lines.ticks[PROPRIOCEPTIVE] == 0
    out = np.empty(6)
    x = np.arange(6.0)
    line_exchange(lines, 0, PROPRIOCEPTIVE, x, out)
    assert np.array_equal(out, x)


@pytest.mark.parametrize("fb", [0.001, 0.04])
def test_line_returns_the_sample_n_ticks_old_then_the_prefill_is_gone(fb):
    sch = _schedule(fb=fb)
    n = sch.ticks("proprioceptive")
    lines = sch.lines(2, 2)
    fill = np.array([0.5, 0.25, 0.0, 0.0])
    line_fill(lines, 1, PROPRIOCEPTIVE, fill)
    out = np.empty(4)
    for k in range(3 * n + 5):
        line_exchange(lines, 1, PROPRIOCEPTIVE, np.full(4, float(k)), out)
        expected = fill if k < n else np.full(4, float(k - n))
        assert np.array_equal(out, expected), k
    assert not lines.buf[0].any()          # row 0 untouched: rows are independent
    line_fill(lines, 1, PROPRIOCEPTIVE, np.full(4, -1.0))
    line_exchange(lines, 1, PROPRIOCEPTIVE, np.zeros(4), out)
    assert np.array_equal(out, np.full(4, -1.0))


def test_lines_do_not_alias_the_caller():
    lines = _schedule(fb=0.002).lines(1, 1)
    x = np.array([1.0, 2.0])
    out = np.empty(2)
    line_exchange(lines, 0, PROPRIOCEPTIVE, x, out)
    x[:] = 99.0                                   # the caller edits its array after the exchange
    line_exchange(lines, 0, PROPRIOCEPTIVE, x, out)
    line_exchange(lines, 0, PROPRIOCEPTIVE, np.zeros(2), out)
    assert np.array_equal(out, [1.0, 2.0])


def test_lead_and_streamed_lines_follow_the_used_pathways():
    s = _schedule(fb=0.04, vest=0.02, vis=0.01, used=(True, False))
    assert s.sensory_lead == 20 and s.lead == 60          # the unused visual channel sets nothing
    assert s.total_ticks == 80
    direct = s.lines(1, 70)
    assert list(direct.ticks) == [40, 20, 0, 0, 40]
    stream = s.lines(1, 70, stream=True)
    assert list(stream.ticks) == [20, 0, 0, 0, 0]           # n_p − d; τ_trans carried by the stamps
    s.register("force", 0.01)
    assert s.lead == 50 and s.held_ticks(FORCE, stream=True) == 0 and s.held_ticks(PROPRIOCEPTIVE, True) == 30
    assert s.held_ticks(VISUAL) == 0 and s.held_ticks(VESTIBULAR) == 20 and s.held_ticks(TRANSMISSION) == 40


def test_the_one_rule():
    s = _schedule(fb=0.03, vest=0.05, used=(True, False), trans=0.02)
    assert s.source_tick("proprioceptive", 100) == 100 - 20 - 30
    assert s.source_tick("vestibular", 100) == 100 - 20 - 50
    assert s.source_tick("proprioceptive", 10) < 0        # before t = 0: the pre-fill value


def test_bad_delays_are_refused_by_name():
    with pytest.raises(ValueError, match="does not divide"):
        DelaySchedule(0.0003, 0.04)
    s = DelaySchedule(0.001, 0.04)
    with pytest.raises(ValueError, match="force delay"):
        s.register("force", -0.01)
    with pytest.raises(ValueError, match="unknown pathway"):
        s.register("smell", 0.01)
    with pytest.raises(ValueError, match="no pathway in use"):
        _ = s.lead
