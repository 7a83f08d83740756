"""``vla collect`` end to end through the CLI: the real simulator, the real expert, real HDF5 files.

Small images (32 px) keep it quick; every episode runs to its natural end.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_helpers import alive, child_pids

from vla.data.episodes import is_complete, list_episodes, read_episode, read_summary

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
VLA = [sys.executable, "-m", "vla.cli"]
TASKS = ["pick_red_cup", "pick_blue_box", "pick_green_bottle", "move_cup_left", "move_box_right"]
SMALL = ["sim.image_size=32", "seed=0", "task=all"]


def vla_collect(*args: str, cwd: Path | None = None, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [*VLA, "collect", *args], cwd=cwd or ROOT, capture_output=True, text=True, timeout=900, env=_env()
    )
    if check and proc.returncode != 0:
        raise AssertionError(
            f"vla collect {' '.join(args)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}"
        )
    return proc


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("LP_NUM_THREADS", "0")
    return env


def _frames(path: Path) -> tuple[np.ndarray, np.ndarray]:
    ep = read_episode(path, images=False)
    return ep.action, ep.state


def _temps(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if ".tmp-" in p.name)


@pytest.fixture(scope="module")
def all_run(tmp_path_factory) -> Path:
    """Two episodes per task (10, seeds 0..9), 2 workers."""
    out = tmp_path_factory.mktemp("collect") / "all"
    proc = vla_collect(*SMALL, "episodes=10", f"out={out}", "workers=2")
    assert "episodes/min" in proc.stdout and "move_box_right" in proc.stdout
    return out


def test_two_episodes_per_task_with_the_documented_schema(all_run: Path):
    files = list_episodes(all_run)
    assert [p.name for p in files] == [f"episode_{i:06d}.hdf5" for i in range(10)]
    assert _temps(all_run) == []
    meta = json.loads((all_run / "collect.json").read_text())
    from vla.sim.tasks import load_task

    counts = {t: [0, 0] for t in TASKS}
    for i, path in enumerate(files):
        with h5py.File(path, "r") as f:
            a = f.attrs
            task = TASKS[i % 5]
            assert a["task"] == task and a["instruction"] == load_task(task).instruction
            assert int(a["seed"]) == i and int(a["episode_index"]) == i
            assert float(a["fps"]) == pytest.approx(30.0) and a["robot"] == "g1_fixed"
            assert int(a["schema_version"]) == 1 and a["config_hash"] == meta["config_hash"]
            rand = json.loads(a["randomization"])
            assert rand["seed"] == i and rand["task"] == task
            success = bool(a["success"])
            assert (a["failure_mode"] == "") == success
            act, st = f["action"], f["obs/state"]
            t = act.shape[0]
            assert act.dtype == np.float32 and act.shape == (t, 31) and st.shape == (t, 31) and t > 100
            for cam in ("head", "wrist"):
                img = f[f"obs/images/{cam}"]
                assert img.dtype == np.uint8 and img.shape == (t, 32, 32, 3)
                assert img.chunks == (1, 32, 32, 3) and img.compression is not None
            assert np.isfinite(act[()]).all() and img[()].std() > 0  # real rendered pixels
        counts[task][0] += 1
        counts[task][1] += int(success)
        read_episode(path)  # the data engineer's full validation, pixels included
    summary = read_summary(all_run)
    assert {t: [c.episodes, c.successes] for t, c in summary.items()} == counts
    assert all(n == 2 and k >= 1 for n, k in counts.values()), counts
    assert (all_run / "config.yaml").is_file() and meta["episode_config"]["episodes"] == 10


def test_same_seed_gives_identical_actions_and_states(all_run: Path, tmp_path: Path):
    # episode 0 again, alone, in this process through the stage function: seed 0, pick_red_cup
    from vla.config import compose_stage
    from vla.stages import collect

    cfg = compose_stage(
        "collect", [*SMALL, "task=pick_red_cup", "episodes=1", f"out={tmp_path}", "progress=false"]
    )
    report = collect.run(cfg)
    assert report["new"] == 1 and report["files"] == 1
    a_act, a_st = _frames(all_run / "episode_000000.hdf5")
    b_act, b_st = _frames(tmp_path / "episode_000000.hdf5")
    np.testing.assert_array_equal(a_act, b_act)
    np.testing.assert_array_equal(a_st, b_st)


@pytest.fixture(scope="module")
def resumed(tmp_path_factory) -> Path:
    """A 3-episode run killed with SIGKILL after its first file, damaged further, then rerun."""
    out = tmp_path_factory.mktemp("collect") / "resume"
    args = [*SMALL, "episodes=3", f"out={out}"]
    proc = subprocess.Popen(
        [*VLA, "collect", *args, "workers=2"],
        cwd=ROOT,
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.time() + 600
    workers: set[int] = set()
    while time.time() < deadline and proc.poll() is None:
        workers |= set(child_pids(proc.pid))
        if list_episodes(out):
            break
        time.sleep(0.05)
    assert proc.poll() is None, f"collect ended before it could be killed: {proc.stderr.read()[-2000:]}"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    # the workers die with their parent (PR_SET_PDEATHSIG), so nothing keeps writing into out
    assert workers, "no worker processes were seen"
    t0 = time.time()
    while any(alive(w) for w in workers) and time.time() - t0 < 30:
        time.sleep(0.1)
    assert not any(alive(w) for w in workers)
    present = {int(p.name[8:14]) for p in list_episodes(out)}
    assert 1 <= len(present) < 3
    # what a kill during writing leaves: a temporary of a dead process and a truncated final file
    missing = sorted(set(range(3)) - present)
    (out / f".episode_{missing[-1]:06d}.hdf5.tmp-999999999-deadbeef").write_bytes(b"\x89HDF partial")
    (out / f"episode_{missing[0]:06d}.hdf5").write_bytes(b"\x89HDF\r\n\x1a\n truncated")
    kept = sorted(present)
    mtimes = {i: (out / f"episode_{i:06d}.hdf5").stat().st_mtime_ns for i in kept}
    rerun = vla_collect(*args, "workers=1")
    assert f"{3 - len(kept)} to run, {len(kept)} kept" in rerun.stdout
    for i in kept:  # complete episodes were kept, not redone
        assert (out / f"episode_{i:06d}.hdf5").stat().st_mtime_ns == mtimes[i]
    return out


def test_resume_after_kill_ends_with_exactly_n_valid_files(resumed: Path, all_run: Path):
    files = list_episodes(resumed)
    assert [p.name for p in files] == [f"episode_{i:06d}.hdf5" for i in range(3)]
    assert _temps(resumed) == []
    for p in files:
        assert is_complete(p)
        read_episode(p)
        # identical to the uninterrupted run's episode with the same index (same seed and task)
        a_act, a_st = _frames(p)
        b_act, b_st = _frames(all_run / p.name)
        np.testing.assert_array_equal(a_act, b_act)
        np.testing.assert_array_equal(a_st, b_st)
    assert sum(c.episodes for c in read_summary(resumed).values()) == 3


def test_changed_config_is_refused_unless_overwrite(resumed: Path, tmp_path: Path):
    out = tmp_path / "copy"
    shutil.copytree(resumed, out)
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    for change in ("episodes=4", "condition=randomized"):
        proc = vla_collect(*SMALL, "episodes=3", f"out={out}", change, check=False)
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: ") and "different config" in lines[0]
        assert "overwrite=true" in lines[0]
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before  # nothing touched
    # workers is not episode-determining: a rerun with more workers just finds everything done
    assert "0 to run, 3 kept" in vla_collect(*SMALL, "episodes=3", f"out={out}", "workers=2").stdout
    # overwrite=true replaces the run: 1 episode of pick_red_cup with seed 4
    vla_collect(
        "sim.image_size=32", "task=pick_red_cup", "seed=4", "episodes=1", f"out={out}", "overwrite=true"
    )
    files = list_episodes(out)
    assert [p.name for p in files] == ["episode_000000.hdf5"]
    ep = read_episode(files[0], images=False)
    assert ep.seed == 4 and ep.task == "pick_red_cup"
    assert ep.config_hash == json.loads((out / "collect.json").read_text())["config_hash"]
    assert set(read_summary(out)) == {"pick_red_cup"}


def test_bad_values_are_one_line_errors(tmp_path: Path, capsys):
    from vla.cli import main

    for bad in ("episodes=0", "shard=2", "workers=0", "sim.cameras=[head]", "compression=zip", "task=nope"):
        with pytest.raises(SystemExit) as info:
            main(["collect", "episodes=2", f"out={tmp_path / 'x'}", "shards=2", bad])
        err = capsys.readouterr().err
        assert info.value.code == 2, (bad, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), (bad, err)
    assert not (tmp_path / "x").exists()


def test_multirun_shards_union_is_exactly_the_unsharded_run(resumed: Path, tmp_path: Path):
    out = tmp_path / "sharded"
    proc = vla_collect("-m", *SMALL, "episodes=3", f"out={out}", "shard=0,1", "shards=2", cwd=tmp_path)
    assert "shard 0/2: 2 to run" in proc.stdout and "shard 1/2: 1 to run" in proc.stdout
    sharded = [p.name for p in list_episodes(out)]
    assert sharded == [p.name for p in list_episodes(resumed)]
    for name in sharded:
        a, b = read_episode(out / name, images=False), read_episode(resumed / name, images=False)
        np.testing.assert_array_equal(a.action, b.action)
        assert a.config_hash == b.config_hash  # shards share the unsharded run's identity
    assert read_summary(out) == read_summary(resumed)


def test_dart_noise_records_executed_actions_apart_from_the_labels(tmp_path: Path, all_run: Path):
    out = tmp_path / "dart"
    args = [*SMALL, "episodes=2", f"out={out}", "noise.std=0.05", "noise.episodes_fraction=0.5"]
    vla_collect(*args)
    meta = json.loads((out / "collect.json").read_text())
    assert meta["episode_config"]["noise"]["std"] == 0.05
    assert "noise" not in json.loads((all_run / "collect.json").read_text())["episode_config"]
    perturbed, clean = read_episode(out / "episode_000000.hdf5"), read_episode(out / "episode_000001.hdf5")
    assert clean.executed_action is None  # episode 1 is outside the perturbed half
    # identical to the noise-free run's episode 1 (same seed, same task)
    np.testing.assert_array_equal(clean.action, _frames(all_run / "episode_000001.hdf5")[0])
    ex = perturbed.executed_action
    assert ex is not None and ex.shape == perturbed.action.shape
    diff = np.abs(ex - perturbed.action)
    assert diff[:, 17:24].max() > 0.02 and diff[:, 24:].max() == 0  # the right arm, never the fingers
    assert not np.array_equal(perturbed.state, _frames(all_run / "episode_000000.hdf5")[1])


def test_config_hash_covers_collisions_only_when_changed():
    """``robot.collisions=model`` (the default) leaves the hash of runs collected before the option
    existed unchanged; ``limbs`` changes the physics, so it changes the hash (no resume across it)."""
    from vla.config import compose_stage
    from vla.stages import collect

    fields = {}
    for mode in ("model", "limbs"):
        cfg = compose_stage("collect", [*SMALL, f"robot.collisions={mode}", "out=unused"])
        fields[mode] = collect.episode_config(cfg)
    assert "collisions" not in fields["model"]["robot"]
    assert fields["limbs"]["robot"]["collisions"] == "limbs"
    assert collect.config_hash(fields["model"]) != collect.config_hash(fields["limbs"])


def test_a_trained_policy_drives_and_the_expert_labels(tmp_path: Path, all_run: Path):
    """DAgger: ``driver.checkpoint`` drives each episode until its handover, the expert labels every frame;
    a checkpoint that does not fit the scene is refused before anything is written."""
    from policy_helpers import save_tiny_checkpoint

    ckpt = save_tiny_checkpoint(tmp_path / "ckpt", 32, seed=0)
    out = tmp_path / "dagger"
    args = [*SMALL, "episodes=2", f"out={out}", f"driver.checkpoint={ckpt}", "driver.handover=[0.3,0.6]"]
    vla_collect(*args)
    driver = json.loads((out / "collect.json").read_text())["episode_config"]["driver"]
    assert len(driver["checkpoint_sha256"]) == 16 and driver["handover"] == [0.3, 0.6]
    for i in range(2):
        ep = read_episode(out / f"episode_{i:06d}.hdf5", images=False)
        n = ep.driven_steps
        assert 9 <= n <= 18 and ep.executed_action is not None
        assert np.abs(ep.executed_action[:n] - ep.action[:n]).max() > 0.05  # the policy's, not the expert's
        np.testing.assert_array_equal(ep.executed_action[n:], ep.action[n:])
        clean = read_episode(all_run / f"episode_{i:06d}.hdf5", images=False)  # same seed, the expert alone
        np.testing.assert_array_equal(ep.state[0], clean.state[0])
        assert not np.array_equal(ep.state[n], clean.state[n])
    assert "nothing to collect" in vla_collect(*args).stdout  # the same driver resumes the run
    big = save_tiny_checkpoint(tmp_path / "ckpt64", 64, seed=0)
    proc = vla_collect(
        *SMALL, "episodes=1", f"out={tmp_path / 'bad'}", f"driver.checkpoint={big}", check=False
    )
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and "image size" in lines[0], proc.stderr
    assert not (tmp_path / "bad").exists()
