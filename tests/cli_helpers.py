"""Run the real ``vla`` CLI in a subprocess and check its outcome (shared by the CLI-level tests)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VLA = [sys.executable, "-m", "vla.cli"]


def vla(*args: str, timeout: float = 900, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``vla <args>`` from the project root (or ``cwd``), output captured."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(
        [*VLA, *args], cwd=cwd or ROOT, capture_output=True, text=True, timeout=timeout, env=env
    )


def ok(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert proc.returncode == 0, f"exit {proc.returncode}:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc


def one_error_line(proc: subprocess.CompletedProcess) -> str:
    """The single ``error: ...`` line of a run that must exit 2 without a traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-1000:], proc.stderr[-2000:])
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


def child_pids(pid: int) -> list[int]:
    """The direct children of process ``pid`` (Linux /proc; empty when it is gone)."""
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False
