"""Child-process lifetime: children never outlive the process that started them.

Used by the rollout worker pool (``vla.rollout.workers``) and by ``vla pipeline``'s stage processes
(``vla.experiment.run_stage_process``): killing a parent, even with SIGKILL, stops its children instead
of leaving them running and writing into its outputs.
"""

from __future__ import annotations

import os
import signal
import sys


def die_with_parent(parent_pid: int) -> None:
    """Ask Linux to SIGTERM this process when its parent dies (no-op elsewhere).

    Call it in the child. If the parent already died before the request took effect, exit at once.
    """
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL("libc.so.6", use_errno=True)
            libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:
        raise SystemExit(1)
