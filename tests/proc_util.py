"""Test helper: kill a child process with SIGKILL once it has written its first checkpoint."""
from __future__ import annotations

import signal
import subprocess
import time
from typing import Callable


def kill_when(proc: subprocess.Popen, ready: Callable[[], bool], timeout: float = 120.0,
              poll: float = 0.01) -> None:
    """Poll ``ready()`` until true (or the process exits / ``timeout`` s pass), then SIGKILL the
    process and reap it; never leaves it running."""
    try:
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end and proc.poll() is None:
            if ready():
                break
            time.sleep(poll)
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
