"""Episode workers on other hosts: the optimizer and two workers each in their own network
namespace (own interfaces, own IP address, no shared loopback), joined by veth pairs to one
bridge, discover each other over the network (UDP only: no shared-memory shortcut) and run one
generation of episodes bit for bit equal to direct mode. Three ways to discover, as the README
describes them: multicast (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET); unicast to ROS_STATIC_PEERS on
a network without multicast; a Fast DDS discovery server (ROS_DISCOVERY_SERVER), also without
multicast. With multicast, one host drops off the network as the generation starts (its link
cut, the worker process still alive: no goodbye on the graph, so the optimizer still counts it
and sends it a chunk), and that chunk is re-sent to the other host after the request timeout.

Needs root and `ip netns` (skipped with the reason otherwise)."""
from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from stance_optimizer import kernels as K

pytestmark = pytest.mark.ros

REPO = pathlib.Path(__file__).resolve().parents[1]
TAG = f"st{os.getpid() % 100000}"
NS = {"opt": f"{TAG}o", "w1": f"{TAG}a", "w2": f"{TAG}b"}
ADDR = {"opt": "10.213.7.1", "w1": "10.213.7.2", "w2": "10.213.7.3"}


def _ip(*args: str, ns: str | None = None, check: bool = True) -> subprocess.CompletedProcess:
    cmd = (["ip", "netns", "exec", ns, "ip"] if ns else ["ip"]) + list(args)
    return subprocess.run(cmd, capture_output=True, text=True, check=check, timeout=20)


def _can_make_namespaces() -> str | None:
    """None when network namespaces can be made here, else why not."""
    if shutil.which("ip") is None:
        return "the 'ip' tool (iproute2) is not installed"
    if os.geteuid() != 0:
        return "network namespaces need root"
    probe = f"{TAG}p"
    r = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if r.returncode != 0:
        return f"'ip netns add' failed: {r.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    return None


MODES = ("subnet", "static_peers", "discovery_server")


@pytest.fixture(params=MODES)
def network(request):
    """Three namespaces on one bridge (in the optimizer's namespace) over veth pairs; multicast
    only in mode 'subnet'. Yields (mode, namespaces)."""
    mode = request.param
    multicast = "on" if mode == "subnet" else "off"
    why = _can_make_namespaces()
    if why:
        pytest.skip(f"cannot make network namespaces: {why}")
    try:
        for ns in NS.values():
            _ip("netns", "add", ns)
            _ip("link", "set", "lo", "up", ns=ns)
        o = NS["opt"]
        _ip("link", "add", "br0", "type", "bridge", ns=o)
        _ip("link", "set", "br0", "type", "bridge", "mcast_snooping", "0", ns=o)
        _ip("addr", "add", f"{ADDR['opt']}/24", "dev", "br0", ns=o)
        _ip("link", "set", "br0", "up", ns=o)
        _ip("link", "set", "br0", "multicast", multicast, ns=o)
        if multicast == "on":
            _ip("route", "add", "224.0.0.0/4", "dev", "br0", ns=o)
        for key in ("w1", "w2"):
            ns, host_end, ns_end = NS[key], f"{TAG}{key}h", f"{TAG}{key}n"
            _ip("link", "add", host_end, "type", "veth", "peer", "name", ns_end)
            _ip("link", "set", ns_end, "netns", ns)
            _ip("link", "set", "dev", ns_end, "name", "eth0", ns=ns)
            _ip("link", "set", host_end, "netns", o)
            _ip("link", "set", host_end, "master", "br0", ns=o)
            _ip("link", "set", host_end, "up", ns=o)
            _ip("addr", "add", f"{ADDR[key]}/24", "dev", "eth0", ns=ns)
            _ip("link", "set", "eth0", "up", "multicast", multicast, ns=ns)
            if multicast == "on":
                _ip("route", "add", "224.0.0.0/4", "dev", "eth0", ns=ns)
        ping = subprocess.run(["ip", "netns", "exec", NS["w1"], "ping", "-c", "1", "-W", "2", ADDR["w2"]],
                              capture_output=True, text=True)
        if ping.returncode != 0 and shutil.which("ping"):
            pytest.fail(f"namespaces made but w1 cannot reach w2: {ping.stdout}{ping.stderr}")
        yield mode, NS
    finally:
        for ns in NS.values():
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)


SERVER_PORT = 11811


def _env(domain: int, mode: str) -> dict[str, str]:
    """The environment of every process, as the README tells a user to set it per mode."""
    env = dict(os.environ)
    for k in ("ROS_STATIC_PEERS", "ROS_DISCOVERY_SERVER"):
        env.pop(k, None)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET",
               FASTDDS_BUILTIN_TRANSPORTS="UDPv4")   # over the veth links, not shared memory
    if mode == "static_peers":
        env["ROS_STATIC_PEERS"] = ";".join(ADDR.values())
    elif mode == "discovery_server":
        env["ROS_DISCOVERY_SERVER"] = f"{ADDR['opt']}:{SERVER_PORT}"
    return env


def _discovery_server(ns: str) -> subprocess.Popen:
    """The Fast DDS discovery server (id 0) on the optimizer's host; the pip wheels ship the binary
    without an rpath to their libraries, so they are named here."""
    venv = pathlib.Path(sys.prefix)
    exe = venv / "bin" / "fast-discovery-server"
    if not exe.exists():
        pytest.skip(f"no Fast DDS discovery server binary at {exe}")
    libs = [venv / "lib", *sorted(venv.glob("lib/python3*/site-packages/ros_fastrtps.libs"))]
    env = dict(os.environ, LD_LIBRARY_PATH=":".join(map(str, libs)))
    return subprocess.Popen(["ip", "netns", "exec", ns, str(exe), "-i", "0", "-l", ADDR["opt"],
                             "-p", str(SERVER_PORT)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


OPTIMIZER = r'''
import json, sys, time
import numpy as np
from stance_optimizer.pool import WorkerPool
from stance_optimizer import kernels as K
rows = np.load(sys.argv[1])
header = np.load(sys.argv[2])
with WorkerPool(timeout=float(sys.argv[4]), graph_period=0.2, chunk_rows=2) as pool:
    n = pool.wait_for_workers(2, timeout=60)
    names = sorted(pool.workers)
    print("WORKERS", json.dumps(names), flush=True)
    sys.stdin.readline()          # the test may cut a host's link first
    t0 = time.monotonic()
    res, reasons = pool.run("episode", header, rows)
    np.save(sys.argv[3], res)
    print("DONE", json.dumps({"wall": time.monotonic() - t0, "redispatched": pool.redispatched,
                              "log": pool.log, "reasons": reasons}), flush=True)
'''


def _rows():
    from ros_util import episode_spec, model
    from stance_controller.episode import EpisodeConfig
    mdl = model()
    spec, p = episode_spec(mdl, REPO / "models" / "presets" / "default.yaml")
    rows = np.repeat(K.pack_episode_rows(spec), 6, axis=0)       # one generation: 6 candidates
    rows[:, 154:224] *= np.linspace(0.5, 1.5, 6)[:, None]         # kp per candidate
    cfg = EpisodeConfig(duration=0.3, tau_fb=p.tau_fb, tau_trans=p.tau_trans)
    return mdl, rows, K.pack_episode_header(cfg)


def test_generation_across_namespaces(network, ros_domain, tmp_path):
    from stance_optimizer.evaluators import DirectBackend
    mode, network = network
    drop_host = mode == "subnet"
    _mdl, rows, header = _rows()
    direct, d_reasons = DirectBackend(nthread=1).run("episode", header, rows)
    np.save(tmp_path / "rows.npy", rows)
    np.save(tmp_path / "header.npy", header)
    env = _env(ros_domain, mode)
    server = _discovery_server(network["opt"]) if mode == "discovery_server" else None
    workers = {k: subprocess.Popen(["ip", "netns", "exec", network[k], sys.executable, "-m",
                                    "stance_optimizer.worker_node", "--suffix", k, "--kernels", "episode",
                                    "--nthread", "1"], env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True)
               for k in ("w1", "w2")}
    opt = subprocess.Popen(["ip", "netns", "exec", network["opt"], sys.executable, "-c", OPTIMIZER,
                            str(tmp_path / "rows.npy"), str(tmp_path / "header.npy"),
                            str(tmp_path / "out.npy"), "10" if drop_host else "60"], env=env,
                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    try:
        for line in opt.stdout:
            lines.append(line)
            if line.startswith("WORKERS"):
                assert json.loads(line[8:]) == ["/stance_worker_w1", "/stance_worker_w2"], line
                if drop_host:
                    # host w2 drops off the network: the link goes down, the process lives on,
                    # nothing says goodbye on the graph (the DDS lease runs ~20 s)
                    _ip("link", "set", "eth0", "down", ns=network["w2"])
                opt.stdin.write("go\n")
                opt.stdin.flush()
            if line.startswith("DONE"):
                break
        opt.wait(timeout=60)
    finally:
        procs = [opt, *workers.values(), *([server] if server else [])]
        for p in procs:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
    stats = json.loads(_ip("-s", "-j", "link", "show", "eth0", ns=network["w1"]).stdout)[0]["stats64"]
    text = "".join(lines)
    # the requests and answers crossed w1's veth link (UDP only, no shared memory)
    assert stats["rx"]["bytes"] > rows.nbytes and stats["tx"]["bytes"] > 0, stats
    assert opt.returncode == 0 and any(ln.startswith("DONE") for ln in lines), text[-3000:]
    done = json.loads(next(ln for ln in lines if ln.startswith("DONE"))[5:])
    np.testing.assert_array_equal(np.load(tmp_path / "out.npy"), direct)
    assert done["reasons"] == d_reasons
    if drop_host:
        assert done["redispatched"] >= 1, done          # w2's chunk went to w1
        assert any("stance_worker_w2" in ln for ln in done["log"]), done
    else:
        assert done["redispatched"] == 0 and done["log"] == [], done
