"""Shipped reference data: paper tables match the paper text; human values match the project reference."""
from __future__ import annotations

import re

import pytest
import yaml

from stance_eval.reference import human_reference, paper_tables

PAPER_ROWS = {"biceps_femoris": "Biceps femoris", "medial_gastrocnemius": "Medial gastrocnemius",
              "lateral_gastrocnemius": "Lateral gastrocnemius", "soleus": "Soleus",
              "tibialis_anterior": "Tibialis anterior", "erector_spinae": "Eractor spinae",
              "rectus_abdominis_1": "Rectus abdominus 1", "rectus_abdominis_2": "Rectus abdominus 2"}


def _paper_text(shared_dir):
    p = shared_dir / "reference" / "paper" / "jiang2016-biped-stance-neural-controller.txt"
    if not p.exists():
        pytest.skip(f"paper text not found at {p} (set STANCE_SHARED to the shared/ folder)")
    return p.read_text(encoding="utf-8")


def _nums(s):
    return [float(x) for x in re.findall(r"-?\d+\.\d+", s)]


def test_paper_tables_match_paper_text(shared_dir):
    text = _paper_text(shared_dir)
    tab = paper_tables()
    for key, label in PAPER_ROWS.items():
        line = next(ln for ln in text.splitlines() if ln.strip().startswith(label) or f"\t{label}\t" in ln)
        assert _nums(line) == tab["table3_deviation"][key], key
    t4 = text[text.index("Table 4. CoP and CoM AP"):]
    t5 = text[text.index("Table 5. Joint angular"):]
    for i, n in enumerate(tab["u_ff_norms"]):
        row4 = next(ln for ln in t4.splitlines() if ln.startswith(f"{n:.2f}\t"))
        assert _nums(row4)[1:] == [tab["table4_range_mm"]["cop_ap"][i], tab["table4_range_mm"]["com_ap"][i]]
        row5 = next(ln for ln in t5.splitlines() if ln.startswith(f"{n:.2f}\t"))
        assert _nums(row5)[1:] == [tab["table5_correlation"][k][i] for k in ("hip-knee", "hip-ankle", "knee-ankle")]
    # Table 3's "number of muscles falling outside" row agrees with the deviations
    for i, n_out in enumerate(tab["table3_n_outside"]):
        assert sum(tab["table3_deviation"][k][i] != 0 for k in PAPER_ROWS) == n_out


def test_human_reference_is_verbatim_subset(shared_dir):
    src = shared_dir / "reference" / "human_quiet_standing.yaml"
    if not src.exists():
        pytest.skip(f"human reference not found at {src}")
    full = {m["id"]: m for m in yaml.safe_load(src.read_text())["metrics"]}
    ours = human_reference()
    assert ours, "no entries shipped"
    for i, e in ours.items():
        assert e == full[i], i


def test_human_reference_values_used_by_report():
    ref = human_reference()
    assert ref["warnica2014_cop_ap_range"]["value"] == {"mean": 20.48, "sd": 6.97}
    assert ref["gunther2009_hip_ankle_correlation"]["value"]["mean"] == -0.91
    for e in ref.values():
        assert "source" in e and ("quote" in e)
