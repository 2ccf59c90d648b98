"""Import rules of the stance packages and of stance_sim's rooms, checked on the sources with ast.

Nothing is imported: every `import` and `from … import` of every source file (lazy ones inside
functions included, relative ones resolved) is classified by the room or package it names.
Rooms (docs/architecture.md, "Rooms of stance_sim"): physics imports no other room and nothing of
ROS; schema imports physics only (no ROS); ros imports physics and schema; tools import physics and
schema; `stance_sim.errors` is shared by all. Packages: stance_sim imports no other stance package,
stance_controller imports neither stance_optimizer nor stance_eval, stance_eval imports neither
stance_optimizer nor stance_controller.
"""
from __future__ import annotations

import ast
import pathlib

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"
ROOMS = ("physics", "schema", "ros", "tools")
MAY_IMPORT = {"physics": {"physics"}, "schema": {"physics", "schema"},
              "ros": {"physics", "schema", "ros"}, "tools": {"physics", "schema", "tools"}}
NO_ROS = ("physics", "schema")
ROS_TOP = {"rclpy", "rosidl_runtime_py", "rosidl_parser", "launch", "launch_ros", "rosbag2_py", "rosgraph_msgs",
           "message_filters", "tf2_ros"}
ROS_SUFFIXES = ("_msgs", "_srvs", "_interfaces")
PACKAGES = ("stance_sim", "stance_controller", "stance_optimizer", "stance_eval")
FORBIDDEN = {"stance_sim": {"stance_controller", "stance_optimizer", "stance_eval"},
             "stance_controller": {"stance_optimizer", "stance_eval"},
             "stance_eval": {"stance_optimizer", "stance_controller"},
             "stance_optimizer": set()}


def module_name(path: pathlib.Path) -> tuple[str, bool]:
    """(dotted name, is a package) of a file under src/<package>/."""
    parts = path.relative_to(SRC).with_suffix("").parts[1:]
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), True
    return ".".join(parts), False


def imports(source: str, module: str, is_package: bool = False) -> list[tuple[int, str]]:
    """(line, absolute dotted name) of everything the source imports; `from a import b` gives a and a.b."""
    pkg = module.split(".") if is_package else module.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(pkg[: len(pkg) - (node.level - 1)] + ([node.module] if node.module else []))
            found.append((node.lineno, base))
            found += [(node.lineno, f"{base}.{a.name}") for a in node.names if a.name != "*"]
    return found


def room_of(name: str) -> str | None:
    """The stance_sim room a dotted name lies in (None outside the rooms)."""
    parts = name.split(".")
    return parts[1] if parts[0] == "stance_sim" and len(parts) > 1 and parts[1] in ROOMS else None


def is_ros(name: str) -> bool:
    """Whether a dotted name belongs to ROS 2 (rclpy, launch, message and service packages)."""
    top = name.split(".")[0]
    return top in ROS_TOP or top.endswith(ROS_SUFFIXES)


def violations(source: str, module: str, is_package: bool = False) -> list[str]:
    """Every import of the source that breaks a room or package rule, as 'module:line imports name'."""
    out = []
    here_pkg, here_room = module.split(".")[0], room_of(module)
    for line, name in imports(source, module, is_package):
        where = f"{module}:{line} imports {name}"
        if name.split(".")[0] in FORBIDDEN.get(here_pkg, set()):
            out.append(f"{where} (package rule)")
        if here_room and room_of(name) and room_of(name) not in MAY_IMPORT[here_room]:
            out.append(f"{where} ({here_room} may import {sorted(MAY_IMPORT[here_room])} only)")
        if here_room in NO_ROS and is_ros(name):
            out.append(f"{where} ({here_room} imports nothing of ROS)")
        if module == "stance_sim.errors" and name.split(".")[0] in PACKAGES:
            out.append(f"{where} (errors imports nothing)")
    return out


def sources(package: str) -> list[pathlib.Path]:
    return sorted((SRC / package / package).rglob("*.py"))


@pytest.mark.parametrize("package", PACKAGES)
def test_package_sources_follow_the_import_rules(package):
    files = sources(package)
    assert files, f"no sources under {SRC / package / package}"
    bad = []
    for path in files:
        module, is_package = module_name(path)
        bad += violations(path.read_text(encoding="utf-8"), module, is_package)
    assert bad == []


def test_every_stance_sim_module_lives_in_a_room():
    """Only __init__ and errors stay at the root; each room is a package (one import path per module)."""
    root = SRC / "stance_sim" / "stance_sim"
    assert sorted(p.name for p in root.glob("*.py")) == ["__init__.py", "errors.py"]
    for room in ROOMS:
        assert (root / room / "__init__.py").is_file(), room
    strays = [p.name for p in root.iterdir() if p.is_dir() and p.name not in (*ROOMS, "__pycache__")]
    assert strays == []


@pytest.mark.parametrize("package", PACKAGES)
def test_no_star_imports(package):
    """No `from x import *` (a star import re-exports a module under a second path)."""
    stars = [f"{module_name(p)[0]}:{n.lineno}" for p in sources(package)
             for n in ast.walk(ast.parse(p.read_text(encoding="utf-8")))
             if isinstance(n, ast.ImportFrom) and any(a.name == "*" for a in n.names)]
    assert stars == []


@pytest.mark.parametrize("source, module, expected", [
    ("def f():\n    from stance_sim.ros.plant_node import main\n", "stance_sim.physics.plant", "physics may import"),
    ("from ..ros import cdr\n", "stance_sim.physics.tick", "physics may import"),
    ("from stance_sim import tools\n", "stance_sim.schema.preset", "schema may import"),
    ("import rclpy\n", "stance_sim.physics.model", "nothing of ROS"),
    ("from std_msgs.msg import Header\n", "stance_sim.schema.contract", "nothing of ROS"),
    ("from stance_sim.tools.render import main\n", "stance_sim.ros.markers", "ros may import"),
    ("from stance_sim.ros import ros_common\n", "stance_sim.tools.render", "tools may import"),
    ("import stance_controller.episode\n", "stance_sim.physics.plant", "package rule"),
    ("from stance_optimizer import cli\n", "stance_controller.graph", "package rule"),
    ("from stance_controller.episode import run_episodes\n", "stance_eval.report", "package rule"),
    ("from stance_sim.physics import model\n", "stance_sim.errors", "errors imports nothing"),
])
def test_checker_flags_each_broken_rule(source, module, expected):
    found = violations(source, module)
    assert found and all(expected in v for v in found), found


def test_checker_allows_the_arrows():
    ok = {"stance_sim.ros.plant_node": "from stance_sim.physics.plant import Plant\nfrom stance_sim.schema import contract\n"
                                       "import rclpy\nfrom stance_sim.errors import StanceError\n",
          "stance_sim.tools.render": "from stance_sim.schema import contract as C\nfrom ..physics.model import load_model\n",
          "stance_sim.schema.preset": "from stance_sim.physics.model import load_model\nfrom .contract import GAIN_NAMES\n",
          "stance_sim.physics.plant": "from . import kernels\nfrom stance_sim.errors import ModelError\n",
          "stance_optimizer.cli": "from stance_controller.episode import run_episodes\nimport stance_eval.report\n"}
    assert [v for module, src in ok.items() for v in violations(src, module)] == []
