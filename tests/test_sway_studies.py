"""Pieces of the sway studies (bench/study_push.py, bench/study_common.py) and the report's push
section, on synthetic data (no simulation): response measures, checkpoint resume, section text."""
from __future__ import annotations

import json
import pathlib
import sys
from types import SimpleNamespace

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench"))
from study_common import Checkpoint  # noqa: E402
from study_push import response  # noqa: E402

from stance_eval.report import push_study_section  # noqa: E402

ARGS = SimpleNamespace(start=1.0, duration=4.0)
PERIOD = 0.001


def _quiet():
    t = np.arange(4001) * PERIOD
    return t, 0.001 * np.sin(2 * np.pi * t)          # R_q = 2 mm


def test_response_peak_and_recovery_time():
    t, q = _quiet()
    bump = np.where(t >= 1.0, 0.02 * np.exp(-(t - 1.0) / 0.2) * np.sin(np.pi * np.clip(t - 1.0, 0, 0.5) / 0.5 + 0.3), 0)
    x = q + bump
    m = response(x, q, +50.0, ARGS.duration, ARGS, PERIOD)
    d = bump[1000:]
    assert m["peak_excursion_m"] == pytest.approx(d.max())
    assert m["quiet_range_m"] == pytest.approx(np.ptp(q[1000:]))
    last_out = np.nonzero(np.abs(d) > 2 * m["quiet_range_m"])[0][-1]
    assert m["recovery_s"] == pytest.approx((last_out + 1) * PERIOD)
    assert 0 < m["recovery_s"] < 1.0 and not m["fell"]
    # pushed backwards the excursion is measured in the push direction (−x)
    assert response(q - bump, q, -50.0, ARGS.duration, ARGS, PERIOD)["peak_excursion_m"] == pytest.approx(d.max())


def test_response_not_recovered_and_fell():
    t, q = _quiet()
    drift = np.where(t >= 1.0, 0.01 * (t - 1.0), 0.0)     # never comes back
    assert response(q + drift, q, 10.0, ARGS.duration, ARGS, PERIOD)["recovery_s"] is None
    # an oscillation that only passes through the band just before the end has not recovered
    ring = np.where(t >= 1.0, 0.02 * np.cos(2 * np.pi * (t - 1.0) / 2.0 + np.pi / 2 - 0.3 * np.pi), 0.0)
    ring[-400:] = 0.0
    assert response(q + ring, q, 10.0, ARGS.duration, ARGS, PERIOD)["recovery_s"] is None
    fell = response(q + drift, q, 10.0, 2.5, ARGS, PERIOD)
    assert fell["fell"] and fell["recovery_s"] is None


def test_checkpoint_resumes_and_refuses_other_settings(tmp_path):
    ck = Checkpoint(tmp_path / "c.json", {"duration": 10})
    ck.put("a", {"x": 1})
    again = Checkpoint(tmp_path / "c.json", {"duration": 10})
    assert "a" in again and again["a"] == {"x": 1}
    with pytest.raises(ValueError, match="c.json"):
        Checkpoint(tmp_path / "c.json", {"duration": 20})


def test_push_section_in_report(tmp_path):
    out = tmp_path / "report"
    out.mkdir()
    assert push_study_section(tmp_path / "rec.mcap", out) == ("", [])
    (tmp_path / "push_response.png").write_bytes(b"\x89PNG")
    doc = {"meta": {}, "cells": {"summary": {"command": "bench/study_push.py --steps 8", "figure": "push_response.png",
                                              "table_markdown": "| preset | direction |\n|---|---|\n| default | forward |\n"}}}
    (tmp_path / "push_bisect.json").write_text(json.dumps(doc))
    text, files = push_study_section(tmp_path / "rec.mcap", out)
    assert "bench/study_push.py --steps 8" in text and "| default | forward |" in text
    assert files == ["push_response.png"] and (out / "push_response.png").read_bytes() == b"\x89PNG"
    (tmp_path / "push_bisect.json").write_text(json.dumps({"meta": {}, "cells": {}}))
    with pytest.raises(ValueError, match="push_bisect.json"):
        push_study_section(tmp_path, out)
