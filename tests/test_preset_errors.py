"""A corrupt preset gets one line naming the file and what is wrong, and no traceback."""
from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.parametrize("content,expect", [
    (b"a: [1, 2\n  b: {", "invalid YAML at line 2"),
    (bytes(range(128, 228)), "not UTF-8 text"),
    (b"u_ff: 3\n", "missing fields"),
])
def test_corrupt_preset_one_line_error(tmp_path, content, expect):
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(content)
    out = subprocess.run([sys.executable, "-m", "stance_controller.episode_cli", "--preset", str(bad)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    last = out.stderr.strip().splitlines()[-1]
    assert str(bad) in last and expect in last, out.stderr
