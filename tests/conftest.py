"""Shared test fixtures: where the reference material lives, OpenSim availability, ROS isolation."""
from __future__ import annotations

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
SHARED = pathlib.Path(os.environ.get("STANCE_SHARED", REPO.parent / "shared")).resolve()
OSIM_DIR = SHARED / "reference" / "opensim"
TOY_OSIM = OSIM_DIR / "ToyLandingModel.osim"
GAIT_OSIM = OSIM_DIR / "gait2392_millard2012muscle.osim"


def require_reference() -> None:
    """Skip the calling test when the OpenSim reference models are not beside the repository."""
    if not (TOY_OSIM.exists() and GAIT_OSIM.exists()):
        pytest.skip(f"OpenSim reference models not found in {OSIM_DIR} (set STANCE_SHARED to the shared/ folder)")


def require_opensim():
    """Return the opensim module, or skip with the reason when it cannot be imported."""
    try:
        import opensim  # noqa: F401
    except Exception as exc:  # pragma: no cover - depends on the environment
        pytest.skip(f"opensim (test oracle) not importable: {exc}")
    return opensim


@pytest.fixture(scope="session")
def shared_dir() -> pathlib.Path:
    return SHARED


@pytest.fixture(scope="session")
def osim_paths():
    require_reference()
    return TOY_OSIM, GAIT_OSIM


@pytest.fixture(scope="session")
def osim():
    return require_opensim()


_DOMAIN_COUNTER = [0]


@pytest.fixture
def ros_domain(monkeypatch):
    """Give the test its own ROS_DOMAIN_ID (distinct per xdist worker and per test) on localhost only."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    wid = int("".join(c for c in worker if c.isdigit()) or 0)
    _DOMAIN_COUNTER[0] += 1
    domain = 10 + (wid * 40 + _DOMAIN_COUNTER[0] + (os.getpid() % 7) * 0) % 200
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return domain
