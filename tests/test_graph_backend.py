"""The optimizer's graph backend: episodes through parameter services, Trigger services and the
status topic, several graphs in parallel under their own namespaces, equal to direct mode."""
from __future__ import annotations

import contextlib
import threading
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros

rclpy = pytest.importorskip("rclpy")

import ros_util as gc  # noqa: E402

DURATION = 0.3   # s of sim time per episode: short, whatever the outcome


@pytest.fixture(scope="module")
def model():
    return gc.model()


def _rows(model, factors, window=None):
    """Episode rows of the shipped preset with its gains scaled by each factor (B = len(factors))."""
    from stance_controller.episode import EpisodeConfig
    from stance_optimizer.kernels import pack_episode_header, pack_episode_rows
    from stance_sim.schema.preset import default_preset_path

    spec, p = gc.episode_spec(model, default_preset_path())
    rows = np.repeat(pack_episode_rows(spec), len(factors), axis=0)
    rows[:, 154:294] *= np.repeat(np.asarray(factors, float), 140).reshape(len(factors), 140)
    header = pack_episode_header(EpisodeConfig(duration=DURATION, tau_fb=p.tau_fb, tau_trans=p.tau_trans,
                                               activation_window=window))
    return header, rows


def test_two_namespaced_graphs_match_direct_mode_bit_for_bit(ros_domain, model):
    from stance_optimizer.evaluators import DirectBackend
    from stance_optimizer.gain_design import gain_cost
    from stance_optimizer.graph_backend import GraphBackend, LocalGraphs
    from stance_optimizer.kernels import unpack_episode_results

    header, rows = _rows(model, [1.0, 0.02, 10.0, 1.0], window=(0.1, DURATION))   # ×10: falls
    ref = unpack_episode_results(*DirectBackend(nthread=1).run("episode", header, rows))
    with LocalGraphs(2) as graphs, GraphBackend(graphs.namespaces, model) as backend:
        res = unpack_episode_results(*backend.run("episode", header, rows))
        used = {o.namespace for o in backend.last_outcomes}
        topics = {t for t, _ in backend.episodes.node.get_topic_names_and_types()}
        graphs.check()
    assert used == {"/stance_graph_0", "/stance_graph_1"}   # both graphs ran episodes at once
    assert "/stance/muscle_states" not in topics and "/clock" not in topics, sorted(topics)
    assert {"/stance_graph_0/clock", "/stance_graph_1/stance/excitation"} <= topics
    assert res.fail_reason == ref.fail_reason
    assert len(set(ref.fail_reason)) > 1           # the candidates differ in outcome
    np.testing.assert_array_equal(res.t_fail, ref.t_fail)
    np.testing.assert_array_equal(res.j_fail, ref.j_fail)
    np.testing.assert_array_equal(res.j_stability, ref.j_stability)
    np.testing.assert_array_equal(gain_cost(res.j_fail, res.j_stability), gain_cost(ref.j_fail, ref.j_stability))
    np.testing.assert_array_equal(res.final_posture, ref.final_posture)
    # the Eq 15 window mean (the joint stage's EMG columns) as direct mode sums it
    np.testing.assert_array_equal(res.mean_activation, ref.mean_activation)
    assert np.isfinite(ref.mean_activation[0]).all()


def test_plant_window_ticks_are_direct_modes():
    from stance_controller.episode import window_ticks as direct
    from stance_sim.ros.plant_node import window_ticks as node

    for window, n, per in [((0.1, 0.3), 300, 0.001), ((2.5, 5.0), 5000, 0.001), ((0.0, 0.0015), 2, 0.001),
                           ((0.0999, 0.2001), 400, 0.0005), (None, 10, 0.001), ((3.0, 4.0), 1000, 0.001)]:
        assert node(window, n, per) == direct(window, n, per), (window, n, per)


def test_pd_controller_keeps_the_contract_and_refusals_name_the_parameter(ros_domain, model):
    """A controller that knows nothing of the stance core (the PD node) is optimised the same way:
    its own parameters through SetParameters, the same job gives the same outcome on either graph,
    another gain another outcome, and a bad value is refused with its name."""
    from stance_optimizer.graph_backend import GraphBackendError, GraphEpisodes, Job, LocalGraphs

    plant = {"preset": "default", "duration": DURATION, "stop_on_failure": True}
    jobs = [Job(plant, {"kp": kp, "kd": 0.5, "u_base": 0.1}) for kp in (2.0, 2.0, 40.0)]
    with LocalGraphs(2, controller="pd") as graphs, \
            GraphEpisodes(graphs.namespaces, controller="stance_pd_controller") as episodes:
        episodes.wait_ready()
        out = episodes.run(jobs)
        with pytest.raises(GraphBackendError, match="u_base"):
            episodes.run([Job(plant, {"u_base": 2.0})])
    assert {o.namespace for o in out[:2]} == {"/stance_graph_0", "/stance_graph_1"}
    assert (out[0].reason, out[0].t_fail, out[0].j_stability) == (out[1].reason, out[1].t_fail, out[1].j_stability)
    np.testing.assert_array_equal(out[0].q, out[1].q)
    assert (out[2].t_fail, out[2].j_stability) != (out[0].t_fail, out[0].j_stability)


def test_stance_optimize_gains_backend_graph_gives_direct_modes_J(tmp_path, ros_domain, model):
    """`stance-optimize gains --backend graph`: the same generations, candidate for candidate and
    J for J (bit for bit), as direct mode."""
    from stance_optimizer import checkpoint, cli
    from stance_optimizer.uff_search import UffCandidate, save_candidates
    from stance_sim.schema.preset import default_preset_path, load_preset

    p = load_preset(default_preset_path(), pair_names=list(model.pair_names))
    u = p.u_ff_array(list(model.pair_names))[model.pair_index]
    cand = UffCandidate(100.0, 10.0, True, 60.0, "", u, p.posture_array("objective"))
    hist = {}
    for backend in ("direct", "graph"):
        run = tmp_path / backend
        save_candidates(run, [cand])
        argv = ["gains", "--out", str(run), "--backend", backend, "--graphs", "2", "--popsize", "4",
                "--max-iter", "2", "--duration", "0.2", "--validate", "0", "--quiet",
                "--targets", repr(cand.norm_sum_squares), "--preset-dir", str(tmp_path / f"presets_{backend}")]
        assert cli.main(argv) == 0
        (ck,) = run.glob("gains_*.pkl")
        hist[backend] = checkpoint.load(ck)["history"]
    assert len(hist["graph"]) == len(hist["direct"]) == 2
    assert len(set(np.concatenate([h.j for h in hist["direct"]]).tolist())) > 1   # the candidates differ
    for g, d in zip(hist["graph"], hist["direct"]):
        np.testing.assert_array_equal(g.x, d.x)
        np.testing.assert_array_equal(g.j, d.j)
        np.testing.assert_array_equal(g.info["t_fail"], d.info["t_fail"])


def test_stance_optimize_joint_backend_graph_gives_direct_modes_J(tmp_path, ros_domain):
    """The joint stage (u_ff and gains together, Eq 15 window means in its cost) through the graph:
    the same candidates, J and window means as direct mode, bit for bit."""
    from stance_optimizer import checkpoint, cli
    from stance_sim.schema.preset import default_preset_path

    hist = {}
    for backend in ("direct", "graph"):
        run = tmp_path / backend
        argv = ["joint", "--out", str(run), "--backend", backend, "--graphs", "2", "--popsize", "4",
                "--stages", "0.2", "--stage-generations", "1", "--stage-sigmas", "0.3",
                "--validate-durations", "0.3", "--validate-top", "1", "--no-preset", "--quiet",
                "--seed-preset", str(default_preset_path())]
        assert cli.main(argv) == 0
        (ck,) = run.glob("joint_*_stage0.pkl")
        hist[backend] = checkpoint.load(ck)["history"]
    (g,), (d,) = hist["graph"], hist["direct"]
    np.testing.assert_array_equal(g.x, d.x)
    np.testing.assert_array_equal(g.j, d.j)
    np.testing.assert_array_equal(g.info["mean_activation"], d.info["mean_activation"])
    assert np.isfinite(d.info["mean_activation"]).all(axis=1).any() and len(set(d.j.tolist())) > 1


def test_a_graph_that_dies_is_reported_not_waited_for(ros_domain):
    from stance_optimizer.graph_backend import GraphBackendError, GraphEpisodes, Job, LocalGraphs

    with LocalGraphs(1, controller="pd") as graphs, \
            GraphEpisodes(graphs.namespaces, controller="stance_pd_controller", alive=graphs.check) as ep:
        ep.wait_ready()
        graphs.procs[0].kill()                       # the plant
        graphs.procs[0].wait(timeout=10)
        with pytest.raises(GraphBackendError, match="exited"):
            ep.run([Job({"duration": 0.2}, {"kp": 1.0})])
        assert all(s.stage == "idle" for s in ep.slots)


# --- lost service responses -------------------------------------------------------------------
NS = "/stance_graph_0"


def _lose_responses(node, suffix: str, count: int | None) -> dict:
    """Serve ``node``'s service ending in ``suffix`` but lose its first ``count`` responses (None:
    all), as DDS does when the server has not yet matched the client's response reader. Returns
    the tally {'served': requests served, 'lost': responses lost}."""
    (srv,) = [s for s in node.services if s.srv_name.endswith(suffix)]
    send, tally = srv.send_response, {"served": 0, "lost": 0}

    def send_response(response, header):
        tally["served"] += 1
        if count is None or tally["lost"] < count:
            tally["lost"] += 1
            return
        send(response, header)

    srv.send_response = send_response   # the SingleThreadedExecutor sends every response through it
    return tally


@contextlib.contextmanager
def _served(domain: int, make_nodes):
    """Nodes from ``make_nodes(context)`` spun on a SingleThreadedExecutor in a thread of this
    process (the graph's side of the services), on ``domain``."""
    from rclpy.executors import SingleThreadedExecutor

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    ex = SingleThreadedExecutor(context=ctx)
    nodes = make_nodes(ctx)
    for n in nodes:
        ex.add_node(n)
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            ex.spin_once(timeout_sec=0.02)

    thread = threading.Thread(target=spin)
    thread.start()
    try:
        yield nodes
    finally:
        stop.set()
        thread.join(timeout=10)
        for n in nodes:
            ex.remove_node(n)
            n.destroy_node()
        ex.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown(context=ctx)


def _pd_graph(ctx):
    from rclpy.parameter import Parameter
    from stance_controller.pd_node import PDControllerNode
    from stance_sim.ros.plant_node import PlantNode

    ns = ["--ros-args", "-r", f"__ns:={NS}"]
    return [PlantNode(context=ctx, cli_args=ns, parameter_overrides=[Parameter("autostart", value=False)]),
            PDControllerNode(context=ctx, cli_args=ns)]


def test_lost_responses_are_resent_and_the_episode_runs_once(ros_domain):
    """The first response of each call (plant and controller parameters, reset, start) is lost
    after the request was served: the backend re-sends each, takes the newest reset's episode,
    runs that episode once and returns the outcome an undisturbed run gives."""
    from stance_optimizer.graph_backend import GraphEpisodes, Job

    job = Job({"preset": "default", "duration": DURATION, "stop_on_failure": True},
              {"kp": 2.0, "kd": 0.5, "u_base": 0.1})
    with _served(ros_domain, _pd_graph) as (plant, pd), \
            GraphEpisodes([NS], controller="stance_pd_controller", call_timeout=0.5, retries=3) as ep:
        begun = []
        begin = plant._begin
        plant._begin = lambda: (begun.append(plant.episode), begin())
        ep.wait_ready()
        (ref,) = ep.run([job])
        tallies = [_lose_responses(plant, "/set_parameters", 1), _lose_responses(pd, "/set_parameters", 1),
                   _lose_responses(plant, "plant/reset", 1), _lose_responses(plant, "plant/start", 1)]
        (out,) = ep.run([job])
    assert [t["lost"] for t in tallies] == [1, 1, 1, 1]            # every call lost a response
    assert [t["served"] for t in tallies[:3]] == [2, 2, 2]         # … and was re-sent
    assert ep.resent >= 3
    assert int(out.values["episode"]) == int(ref.values["episode"]) + 2   # the re-sent reset's number
    assert begun == [int(ref.values["episode"]), int(out.values["episode"])]   # one run per job
    assert out.reason == ref.reason and out.tick == ref.tick and out.tick > 0
    assert (out.t_fail, out.j_stability) == (ref.t_fail, ref.j_stability)
    np.testing.assert_array_equal(out.q, ref.q)


def test_a_service_that_never_answers_is_named_after_bounded_retries(ros_domain):
    """A plant whose parameter service serves every request but never gets a response through:
    after 1 + retries tries (0.2 + 0.4 + 0.8 s) GraphBackendError names the node and the
    service, and the graph is free again."""
    from rclpy.node import Node
    from std_srvs.srv import Trigger
    from stance_optimizer.graph_backend import GraphBackendError, GraphEpisodes, Job

    def nodes(ctx):
        plant = Node("stance_plant", namespace=NS, context=ctx)
        for name in ("stance/plant/reset", "stance/plant/start"):
            plant.create_service(Trigger, name, lambda req, resp: resp)
        return [plant, Node("stance_pd_controller", namespace=NS, context=ctx)]

    with _served(ros_domain, nodes) as (plant, _), \
            GraphEpisodes([NS], controller="stance_pd_controller", call_timeout=0.2, retries=2) as ep:
        tally = _lose_responses(plant, "/set_parameters", None)
        ep.wait_ready()
        t0 = time.monotonic()
        with pytest.raises(GraphBackendError, match=f"{NS}/stance_plant: no response from "
                                                    f"{NS}/stance_plant/set_parameters .*3 tries"):
            ep.run([Job({"duration": 0.2}, {"kp": 1.0})])
        waited = time.monotonic() - t0
        assert all(s.stage == "idle" and s.call is None for s in ep.slots)
    assert tally["served"] == 3
    assert 1.4 <= waited < 10.0, waited
