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
