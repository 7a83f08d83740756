"""The command line: stage listing, composed configs, one-line errors with exit code 2."""

import subprocess
import sys
from pathlib import Path

import pytest

VLA = [sys.executable, "-m", "vla.cli"]
ROOT = Path(__file__).resolve().parents[1]


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([*VLA, *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def test_help_lists_existing_stages():
    res = run("--help")
    assert res.returncode == 0
    assert "render" in res.stdout
    # Only stages whose module exists are listed.
    from vla.cli import available_stages

    for name in available_stages():
        assert f"  {name} " in res.stdout


def test_cfg_job_prints_composed_config_with_overrides():
    res = run("render", "task=pick_blue_box", "seed=3", "--cfg", "job")
    assert res.returncode == 0, res.stderr
    assert "name: pick_blue_box" in res.stdout
    assert "seed: 3" in res.stdout
    assert "image_size: 128" in res.stdout


@pytest.mark.parametrize(
    "override, needle",
    [
        ("task=no_such_task", "unknown task 'no_such_task'"),
        ("robot=g1_flying", "unknown robot 'g1_flying'"),
        ("no_such_key=1", "unknown key 'no_such_key'"),
        ("sim.no_such_key=1", "unknown key 'sim.no_such_key'"),
        ("seed=abc", "seed"),
        ("sim.image_size=3", "sim.image_size"),
        ("sim.render_quality=ugly", "render_quality"),
    ],
)
def test_bad_override_is_one_line_exit_2(override, needle):
    res = run("render", override)
    assert res.returncode == 2, (res.stdout, res.stderr)
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("error: ") and needle in lines[0]
    assert "Traceback" not in res.stderr


def test_unknown_stage_exit_2():
    res = run("frobnicate")
    assert res.returncode == 2
    assert res.stderr.strip().startswith("error: unknown stage 'frobnicate'")


def test_render_writes_png_and_config(tmp_path):
    out = tmp_path / "scene.png"
    res = run("render", "task=pick_blue_box", "seed=3", "sim.image_size=32", f"out={out}")
    assert res.returncode == 0, res.stderr
    import numpy as np
    from PIL import Image

    img = np.asarray(Image.open(out))
    assert img.shape == (32, 64, 3) and img.dtype == np.uint8
    assert img.std() > 5  # a real picture, not a blank frame
    saved = (tmp_path / "scene.yaml").read_text()
    assert "pick_blue_box" in saved and "seed: 3" in saved
