"""Controller presets: schema, round trip, every rejection, and the paper's Table 2 preset."""
from __future__ import annotations

import copy
import math
import pathlib

import numpy as np
import pytest
import yaml

from conftest import REPO, SHARED
from stance_controller.gains import GAIN_NAMES
from stance_sim.schema.preset import (JOINT_NAMES, Preset, load_preset, save_preset, validate,
                                      validate_delays, validate_gains, validate_uff)
from stance_sim.errors import PresetError

PAIRS = [f"pair{i:02d}" for i in range(35)]
PAPER = SHARED / "reference" / "paper" / "jiang2016-biped-stance-neural-controller.txt"
PAPER_PRESET = REPO / "models" / "presets" / "paper_table2.yaml"


def _doc() -> dict:
    rng = np.random.default_rng(2)
    post = {n: float(v) for n, v in zip(JOINT_NAMES, rng.uniform(-0.3, 0.3, 7))}
    return {
        "name": "synthetic_1",
        "model": "stance70",
        "muscle_set": "gait2392",
        "delays": {"tau_fb": 0.04, "tau_trans": 0.04},
        "posture": {"initial": dict(post), "objective": {k: v * 0.5 for k, v in post.items()}},
        "u_ff": {p: float(v) for p, v in zip(PAIRS, rng.uniform(0.01, 0.3, 35))},
        "gains": {g: float(v) for g, v in zip(GAIN_NAMES, rng.uniform(0, 0.5, 18))},
        "provenance": {"command": "stance-optimize gains --seed 3", "seed": 3, "J": 12.5,
                       "generations": 750, "date": "2024-01-01"},
    }


def test_round_trip(tmp_path):
    p = validate(_doc(), pair_names=PAIRS, period=0.001)
    path = tmp_path / "p.yaml"
    save_preset(p, path)
    q = load_preset(path, pair_names=PAIRS, period=0.0005)
    assert q == p
    assert q.complete and q.kind == "full"
    assert np.array_equal(q.gains_array(), [_doc()["gains"][g] for g in GAIN_NAMES])
    assert np.array_equal(q.u_ff_array(list(reversed(PAIRS))), [_doc()["u_ff"][n] for n in reversed(PAIRS)])
    assert q.posture_array("initial").shape == (7,)
    assert q.provenance["seed"] == 3


def _mutate(fn):
    d = copy.deepcopy(_doc())
    fn(d)
    return d


REJECTIONS = [
    ("u_ff count", lambda d: d["u_ff"].pop("pair03"), r"u_ff: missing names \['pair03'\]"),
    ("u_ff unknown", lambda d: d["u_ff"].update(bogus=0.1), r"u_ff: unknown names \['bogus'\]"),
    ("u_ff nan", lambda d: d["u_ff"].update(pair04=float("nan")), r"u_ff\.pair04: value must be finite"),
    ("u_ff range", lambda d: d["u_ff"].update(pair05=1.5), r"u_ff\.pair05: .*\[0, 1\]"),
    ("u_ff missing", lambda d: d.pop("u_ff"), r"missing fields \['u_ff'\]"),
    ("gain unknown", lambda d: d["gains"].update(kp_neck=0.1), r"gains: unknown names \['kp_neck'\]"),
    ("gain missing", lambda d: d["gains"].pop("kd_biarticular"), r"gains: missing names \['kd_biarticular'\]"),
    ("gain text", lambda d: d["gains"].update(kp_hip_ext="high"), r"gains\.kp_hip_ext: expected a number"),
    ("gain bool", lambda d: d["gains"].update(kp_hip_ext=True), r"gains\.kp_hip_ext: expected a number"),
    ("gain inf", lambda d: d["gains"].update(kd_knee_ext=float("inf")), r"gains\.kd_knee_ext: value must be finite"),
    ("delay negative", lambda d: d["delays"].update(tau_fb=-0.01), r"delays\.tau_fb: a delay must be ≥ 0"),
    ("delay period", lambda d: d["delays"].update(tau_trans=0.0405), r"delays\.tau_trans: .*multiple"),
    ("delay extra", lambda d: d["delays"].update(tau_act=0.02), r"delays: expected exactly tau_fb and tau_trans"),
    ("posture joint", lambda d: d["posture"]["initial"].pop("knee_angle_l"), r"posture\.initial: missing names"),
    ("posture degrees", lambda d: d["posture"]["objective"].update(lumbar_extension=12.0),
     r"posture\.objective\.lumbar_extension: .*radians"),
    ("model", lambda d: d.update(model="gait2392"), r"model: must be one of"),
    ("muscle_set", lambda d: d.update(muscle_set="rajagopal"), r"muscle_set: must be one of"),
    ("unknown field", lambda d: d.update(gain=1), r"unknown fields \['gain'\]"),
    ("kind", lambda d: d.update(kind="partial"), r"kind: must be one of"),
    ("gains_only with u_ff", lambda d: d.update(kind="gains_only"), r"u_ff: a gains_only preset must not"),
    ("name", lambda d: d.update(name="my preset!"), r"name: expected"),
]


@pytest.mark.parametrize("label,mutation,message", REJECTIONS, ids=[r[0] for r in REJECTIONS])
def test_rejections_name_the_field(label, mutation, message, tmp_path):
    doc = _mutate(mutation)
    with pytest.raises(PresetError, match=message):
        validate(doc, pair_names=PAIRS, period=0.001)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(PresetError, match=message):
        load_preset(path, pair_names=PAIRS, period=0.001)


def test_yaml_exponent_without_dot_hint(tmp_path):
    text = yaml.safe_dump(_doc()).replace("tau_fb: 0.04", "tau_fb: 4e-2")
    path = tmp_path / "p.yaml"
    path.write_text(text)
    with pytest.raises(PresetError, match=r"delays\.tau_fb: expected a number.*4\.0e-2"):
        load_preset(path, pair_names=PAIRS)


def test_parameter_callback_validators():
    assert list(validate_gains(_doc()["gains"])) == list(GAIN_NAMES)
    assert list(validate_uff(_doc()["u_ff"], PAIRS)) == PAIRS
    assert validate_delays(0.04, 0.02, 0.001) == (0.04, 0.02)
    assert validate_delays(0.04, 0.0) == (0.04, 0.0)
    with pytest.raises(PresetError, match=r"delays\.tau_fb"):
        validate_delays(0.04, 0.04, 0.0003)
    with pytest.raises(PresetError, match=r"u_ff: expected 35 values"):
        validate_uff({"a": 0.1})
    with pytest.raises(PresetError, match="u_ff: the model gives 3 pair names"):
        validate_uff(_doc()["u_ff"], ["a", "b", "c"])


def test_gains_only_preset_has_no_uff(tmp_path):
    d = _doc()
    d.pop("u_ff")
    d["kind"] = "gains_only"
    p = validate(d)
    assert not p.complete
    with pytest.raises(PresetError, match="u_ff"):
        p.u_ff_array(PAIRS)
    save_preset(p, tmp_path / "g.yaml")
    assert load_preset(tmp_path / "g.yaml") == p


def test_unreadable_files(tmp_path):
    with pytest.raises(PresetError, match="cannot read"):
        load_preset(tmp_path / "absent.yaml")
    (tmp_path / "x.yaml").write_text("name: [unclosed")
    with pytest.raises(PresetError, match="invalid YAML"):
        load_preset(tmp_path / "x.yaml")


def _table2_row(norm: str) -> list[float]:
    lines = PAPER.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("Table 2."))
    row = next(line for line in lines[start:start + 20] if line.startswith(norm + "\t"))
    return [float(x) for x in row.split("\t")[1:]]


def test_paper_table2_preset_matches_the_paper():
    if not PAPER.exists():
        pytest.skip(f"paper text not found at {PAPER} (set STANCE_SHARED to the shared/ folder)")
    p = load_preset(PAPER_PRESET)
    assert p.kind == "gains_only" and not p.complete and p.name == "paper_table2"
    assert (p.tau_fb, p.tau_trans) == (0.04, 0.04)
    # Table 2 column order: l_ex, h_ex, a_ex, k_ex, l_fl, h_fl, a_fl, k_fl, bi (kp then kd each)
    cols = ["lumbar_ext", "hip_ext", "ankle_ext", "knee_ext",
            "lumbar_flex", "hip_flex", "ankle_flex", "knee_flex", "biarticular"]
    vals = _table2_row("2.07")
    for j, c in enumerate(cols):
        assert p.gains[f"kp_{c}"] == vals[2 * j] and p.gains[f"kd_{c}"] == vals[2 * j + 1], c
    # Table 1 (deg, paper sign = −OpenSim sign): q1..q7 = 12, 6, 1, −2, 6, 1, −2
    deg = [12, 6, 1, -2, 6, 1, -2]
    assert np.allclose(p.posture_array("objective"), [-math.radians(q) for q in deg], atol=1e-15)
    assert "u_ff" in p.provenance.get("incomplete", [])


def test_joint_names_match_the_model_module():
    model = pytest.importorskip("stance_sim.physics.model", reason="stance_sim.physics.model not available yet")
    assert tuple(model.JOINT_NAMES) == JOINT_NAMES


def test_model_card_pair_names(tmp_path):
    model_mod = pytest.importorskip("stance_sim.physics.model", reason="stance_sim.physics.model not available yet")
    card = REPO / "models" / "stance70.yaml"
    if not card.exists():
        pytest.skip(f"model card {card} not written yet")
    m = model_mod.load_model()
    assert len(m.pair_names) == 35 and len(m.pair_index) == 70 and len(m.groups) == 70
    from stance_controller.gains import expand_gains, pd_pattern
    from stance_controller.neural import expand_pairs
    kp, kd = expand_gains(pd_pattern(1.0, 1.0), m.groups)
    assert kp.shape == (1, 70) and set(np.unique(kp)) == {0.2, 0.5, 1.0}
    u = expand_pairs(np.arange(35.0), np.asarray(m.pair_index))
    assert [m.pair_names[int(i)] for i in u[0]] == [m.pair_names[i] for i in m.pair_index]
    d = _doc()
    d["u_ff"] = {n: 0.05 for n in m.pair_names}
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(d))
    p = load_preset(path)                       # pair names taken from the model card
    assert list(p.u_ff) == list(m.pair_names)
    d["u_ff"]["not_a_pair"] = d["u_ff"].pop(m.pair_names[0])
    path.write_text(yaml.safe_dump(d))
    with pytest.raises(PresetError, match="u_ff: unknown names"):
        load_preset(path)


def test_model_card_groups_and_pairs_fit_the_controller():
    from stance_controller.gains import GROUPS, expand_gains, pd_pattern
    from stance_controller.neural import expand_pairs
    card = REPO / "models" / "stance70.yaml"
    if not card.exists():
        pytest.skip(f"model card {card} not written yet")
    muscles = yaml.safe_load(card.read_text())["muscles"]
    assert len(muscles) == 70
    groups = [m["group"] for m in muscles]
    assert set(groups) <= set(GROUPS) and set(groups) == set(GROUPS)
    pairs = list(dict.fromkeys(m["pair"] for m in muscles))
    assert len(pairs) == 35
    pair_index = np.array([pairs.index(m["pair"]) for m in muscles])
    assert np.all(np.bincount(pair_index) == 2)
    kp, kd = expand_gains(pd_pattern(1.0, 0.5), groups)
    scale = {"biarticular": 0.2}
    for j, g in enumerate(groups):
        s = scale.get(g, 1.0 if g.endswith("_ext") else 0.5)
        assert kp[0, j] == pytest.approx(s) and kd[0, j] == pytest.approx(0.5 * s)
    u = expand_pairs(np.arange(35.0), pair_index)
    for j, m in enumerate(muscles):
        assert u[0, j] == pairs.index(m["pair"])
    d = _doc()
    d["u_ff"] = {n: 0.05 for n in pairs}
    assert list(validate(d, pair_names=pairs).u_ff) == pairs
