"""``stance-convert-model``: regenerate models/stance70.xml and models/stance70.yaml."""
from __future__ import annotations

import argparse
import pathlib
import sys

from stance_sim.errors import ModelError
from .convert import write


def _default_dirs() -> tuple[pathlib.Path, pathlib.Path]:
    repo = pathlib.Path(__file__).resolve().parents[5]
    return repo.parent / "shared" / "reference" / "opensim", repo / "models"


def main(argv: list[str] | None = None) -> int:
    osim_dir, out_dir = _default_dirs()
    ap = argparse.ArgumentParser(prog="stance-convert-model", description=__doc__)
    ap.add_argument("--toy", type=pathlib.Path, default=osim_dir / "ToyLandingModel.osim",
                    help="ToyLandingModel.osim (geometry, paths, contact)")
    ap.add_argument("--gait", type=pathlib.Path, default=osim_dir / "gait2392_millard2012muscle.osim",
                    help="gait2392_millard2012muscle.osim (muscle parameters)")
    ap.add_argument("--out", type=pathlib.Path, default=out_dir, help="output folder")
    a = ap.parse_args(argv)
    try:
        x, y = write(a.toy, a.gait, a.out)
    except ModelError as exc:
        print(f"stance-convert-model: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {x}\nwrote {y}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
