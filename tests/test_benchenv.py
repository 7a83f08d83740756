"""The benchmark scripts' process helpers (``scripts/_benchenv.py``, ``scripts/bench_grpo.py``): a time
limit stops a child even when the benchmark was launched with SIGINT ignored (a shell's background job),
and the GRPO benchmark reads the last complete iteration of a run being written."""

import json
import signal
import sys

from script_loader import load_script


def test_run_stops_a_child_launched_with_sigint_ignored(tmp_path):
    benchenv = load_script("_benchenv")
    noted = []
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # what `cmd &` in a script does
    try:
        rc, seconds = benchenv.run(
            [sys.executable, "-c", "import time; time.sleep(60)"],
            limit_s=1.0,
            on_limit=lambda: noted.append(True),
            grace_s=30.0,
        )
    finally:
        signal.signal(signal.SIGINT, previous)
    assert noted == [True]
    assert rc == -signal.SIGINT  # stopped by its KeyboardInterrupt, not killed after the grace
    assert seconds < 20.0


def test_run_within_its_limit_returns_the_exit_code():
    benchenv = load_script("_benchenv")
    noted = []
    rc, _ = benchenv.run(
        [sys.executable, "-c", "raise SystemExit(3)"], limit_s=60.0, on_limit=lambda: noted.append(1)
    )
    assert rc == 3 and noted == []


def test_last_row_skips_a_line_being_written(tmp_path):
    bench_grpo = load_script("bench_grpo")
    metrics = tmp_path / "metrics.jsonl"
    assert bench_grpo._last_row(metrics) == 0
    metrics.write_text(json.dumps({"iteration": 1}) + "\n" + json.dumps({"iteration": 2}) + "\n")
    assert bench_grpo._last_row(metrics) == 2
    metrics.write_text(metrics.read_text() + '{"iteration": 3, "succ')
    assert bench_grpo._last_row(metrics) == 2
