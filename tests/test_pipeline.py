"""``vla pipeline``: override formatting, experiment validation, reuse decisions, and a real two-stage
experiment (the expert through eval) whose rerun reuses the finished stage."""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
import time

import pytest
import torch
import yaml
from bc_data import shared_dataset
from cli_helpers import ROOT, alive, child_pids, ok, one_error_line, vla
from policy_helpers import save_tiny_checkpoint

from vla.config import CONFIG_DIR
from vla.errors import ConfigError
from vla.experiment import (
    StageRun,
    format_value,
    parse_needs,
    parse_stages,
    plan,
    shown_command,
    to_overrides,
)


def test_overrides_are_hydra_syntax():
    args = {
        "task": "all",
        "sim": {"image_size": 64},
        "video": True,
        "instruction": "grab the cup's handle",
        "raw": ["a/b", "c"],
        "x": None,
        "lr": 0.001,
        "flag": "true",
    }
    out = to_overrides(args)
    assert out == [
        "task=all",
        "sim.image_size=64",
        "video=true",
        "instruction='grab the cup\\'s handle'",
        "raw=[a/b,c]",
        "x=null",
        "lr=0.001",
        "flag='true'",
    ]
    assert shlex.split(shlex.join(out)) == out
    assert format_value("data/demo/eval") == "data/demo/eval"


def test_experiment_entries_are_validated_and_seeds_shift():
    runs = parse_stages(
        [{"collect": {"out": "o", "seed": 3}}, {"eval": {"out": "e", "seed": 100}}], seed_offset=2
    )
    assert [(r.stage, r.args["seed"]) for r in runs] == [("collect", 5), ("eval", 102)]
    with pytest.raises(ConfigError, match="unknown stage 'fly'"):
        parse_stages([{"fly": {"out": "o", "seed": 0}}])
    with pytest.raises(ConfigError, match="has no seed"):
        parse_stages([{"collect": {"out": "o"}}])
    with pytest.raises(ConfigError, match="has no out"):
        parse_stages([{"collect": {"seed": 0}}])
    with pytest.raises(ConfigError, match="non-empty list"):
        parse_stages([])


def test_a_train_entry_may_name_its_data_parallel_processes():
    (train,) = parse_stages([{"train": {"out": "o", "seed": 0, "nproc": 2, "batch_size": 32}}])
    assert train.nproc == 2 and "nproc" not in train.args  # a launch option, not a Hydra override
    assert parse_stages([{"eval": {"out": "e", "seed": 0}}])[0].nproc == 1
    assert shown_command(["train", "steps=5"], 2) == [
        "torchrun", "--standalone", "--nproc_per_node=2", "-m", "vla.cli", "train", "steps=5",
    ]  # fmt: skip
    assert shown_command(["eval", "task=all"]) == ["vla", "eval", "task=all"]
    with pytest.raises(ConfigError, match=r"stage 1 \(eval\): nproc=2 is only for train stages"):
        parse_stages([{"eval": {"out": "e", "seed": 0, "nproc": 2}}])
    for bad in (0, "2", 1.5, True):
        with pytest.raises(ConfigError, match="nproc=.* is invalid: give a whole number >= 1"):
            parse_stages([{"train": {"out": "o", "seed": 0, "nproc": bad}}])


def test_reuse_decisions_follow_the_outputs_on_disk(tmp_path):
    conv = StageRun(0, "convert", {"out": str(tmp_path / "ds"), "seed": 0})
    assert plan(conv) == ("run", [])
    (tmp_path / "ds" / "meta").mkdir(parents=True)
    (tmp_path / "ds" / "meta" / "vla_convert.yaml").write_text("raw: x\n")
    assert plan(conv) == ("reuse", [])

    train = StageRun(1, "train", {"out": str(tmp_path / "run"), "steps": 30, "seed": 0})
    assert plan(train) == ("run", [])
    last = tmp_path / "run" / "checkpoints" / "last"
    last.mkdir(parents=True)
    (last / "meta.json").write_text(json.dumps({"step": 20, "policy": "tiny"}))
    assert plan(train) == ("resume", ["resume=true"])
    (last / "meta.json").write_text(json.dumps({"step": 30, "policy": "tiny"}))
    assert plan(train) == ("reuse", [])

    ev = StageRun(2, "eval", {"out": str(tmp_path / "ev"), "seed": 0})
    assert plan(ev) == ("run", [])
    (tmp_path / "ev").mkdir()
    (tmp_path / "ev" / "metrics.json").write_text("{}")
    assert plan(ev) == ("reuse", [])
    assert plan(StageRun(3, "collect", {"out": str(tmp_path / "c"), "seed": 0})) == ("run", [])


def test_committed_experiments_compose(tmp_path):
    import importlib

    from hydra.core.config_store import ConfigStore

    from vla.cli import STAGES, validate

    names = sorted(p.stem for p in (CONFIG_DIR / "experiment").glob("*.yaml"))
    assert {"demo", "act_cpu"} <= set(names)
    token_ckpt = save_tiny_checkpoint(tmp_path / "tokens", 32, head="tokens")
    proc = ok(vla("pipeline", "experiment=act_cpu", "dry_run=true", timeout=120))
    assert proc.stdout.count("dry_run") >= 6 and "vla train policy=act" in proc.stdout
    for name in names:
        spec = yaml.safe_load((CONFIG_DIR / "experiment" / f"{name}.yaml").read_text())
        parse_needs(spec.get("needs"), name, names)  # every need names a committed experiment
        runs = parse_stages(spec["stages"])
        for run in runs:  # each stage's overrides compose and validate in that stage's own config

            def at_root(v):
                if isinstance(v, list):  # e.g. train dataset=[<dir>, ${root}/<dir>]
                    return [at_root(x) for x in v]
                return v.replace("${root}", "/tmp/x") if isinstance(v, str) else v

            args = {k: at_root(v) for k, v in run.args.items()}
            if run.stage == "convert":
                continue  # its raw dir must exist
            if run.stage == "eval":  # the checkpoint does not exist yet: the expert stands in (no network)
                args["checkpoint"] = "expert"
                args.pop("quantize", None)
            if run.stage == "grpo":  # its start comes from another experiment: a real token one stands in
                args["checkpoint"] = str(token_ckpt)
            if run.stage == "train" and "init_from" in args:  # a fine-tune's start: likewise
                args["init_from"] = str(token_ckpt)
            if run.stage == "collect" and "driver.checkpoint" in args:  # DAgger's driving policy: likewise
                args["driver.checkpoint"] = str(token_ckpt)
            module = importlib.import_module(STAGES[run.stage])
            ConfigStore.instance().store(name=f"{run.stage}_schema", node=module.SCHEMA)
            validate(run.stage, module.SCHEMA, to_overrides(args), multirun=False)  # SystemExit(2) on error


def test_stage_entries_share_settings_through_a_yaml_merge_key():
    # act_film_multi300_more writes its eight collects' common settings once (&collect, <<: *collect)
    proc = ok(
        vla("pipeline", "experiment=act_film_multi300_more", "dry_run=true", "run_needs=false", timeout=120)
    )
    collects = [shlex.split(line) for line in proc.stdout.splitlines() if line.startswith("vla collect ")]
    assert len(collects) == 8
    seeds = []
    for argv in collects:
        args = dict(a.split("=", 1) for a in argv[2:])
        assert {k: args[k] for k in ("episodes", "workers", "sim.image_size", "noise.std", "noise.tau")} == {
            "episodes": "100",
            "workers": "2",
            "sim.image_size": "64",
            "noise.std": "0.05",
            "noise.tau": "0.3",
        }
        seeds.append(int(args["seed"]))
        assert (args.get("condition") == "randomized") == (int(args["seed"]) >= 4500)
        assert args["out"].endswith(("_n_", "_r_")[int(args["seed"]) >= 4500] + args["task"])
    assert seeds == [4000, 4100, 4200, 4300, 4500, 4600, 4700, 4800]


def test_average_stage_mixes_checkpoints_and_the_pipeline_reuses_it(tmp_path):
    from safetensors.torch import load_file

    from vla.policies import read_meta
    from vla.policies.checkpoint import resolve_checkpoint_dir

    a = save_tiny_checkpoint(tmp_path / "a", 32, seed=0)
    b = save_tiny_checkpoint(tmp_path / "b", 32, seed=1)
    out = tmp_path / "wise"
    args = (f"checkpoints=[{a},{b}]", "weights=[3,1]", f"out={out}")
    shown = ok(vla("average", *args, timeout=300)).stdout
    assert "vla average" in shown and "0.75" in shown and "0.25" in shown
    assert resolve_checkpoint_dir(out) == (out / "000000").resolve()  # eval's checkpoint=<out> finds it
    assert (out / "average.yaml").is_file() and read_meta(out)["averaged_weights"] == [0.75, 0.25]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["weights"] == [0.75, 0.25]
    assert summary["members"] == [str(resolve_checkpoint_dir(d)) for d in (a, b)]
    assert 0 < summary["seconds"] < 60
    wa, wb, mixed = (load_file(str(resolve_checkpoint_dir(d) / "model.safetensors")) for d in (a, b, out))
    k = next(k for k, v in wa.items() if v.is_floating_point() and v.numel() > 100)
    torch.testing.assert_close(mixed[k], 0.75 * wa[k] + 0.25 * wb[k])
    assert plan(StageRun(0, "average", {"out": str(out), "seed": 0})) == ("reuse", [])
    assert plan(StageRun(0, "average", {"out": str(tmp_path / "other"), "seed": 0})) == ("run", [])
    before = (out / "000000" / "model.safetensors").read_bytes()
    assert "exists" in one_error_line(vla("average", *args, timeout=300))
    assert (out / "000000" / "model.safetensors").read_bytes() == before
    line = one_error_line(vla("average", f"checkpoints=[{a},{tmp_path / 'nope'}]", f"out={tmp_path / 'x'}"))
    assert "does not exist" in line and not (tmp_path / "x").exists()
    line = one_error_line(
        vla("average", f"checkpoints=[{a},{resolve_checkpoint_dir(a)}]", f"out={tmp_path / 'x'}")
    )
    assert "the same checkpoint" in line and not (tmp_path / "x").exists()


def test_bad_experiment_is_one_line():
    line = one_error_line(vla("pipeline", "experiment=nope", timeout=120))
    assert "unknown experiment 'nope'" in line


def _experiment_tree(tmp_path, monkeypatch, name: str, root, stages: list) -> None:
    """A config tree (``$VLA_CONFIG_DIR``) with one more experiment, ``name``, of these ``stages``."""
    exp_dir = tmp_path / "configs"
    (exp_dir / "experiment").mkdir(parents=True)
    for item in CONFIG_DIR.iterdir():
        if item.name != "experiment":
            (exp_dir / item.name).symlink_to(item)
    spec = {"name": name, "root": str(root), "stages": stages}
    (exp_dir / "experiment" / f"{name}.yaml").write_text(
        "# @package _global_\n" + yaml.safe_dump(spec, sort_keys=False)
    )
    monkeypatch.setenv("VLA_CONFIG_DIR", str(exp_dir))


def _mini_experiment(tmp_path, monkeypatch, episodes: int = 1):
    """A config tree with one more experiment, ``mini``: the expert through eval on pick_red_cup."""
    root = tmp_path / "exp"
    stage = {
        "checkpoint": "expert",
        "task": "pick_red_cup",
        "episodes": episodes,
        "seed": 7,
        "sim.image_size": 32,
        "out": "${root}/eval",
        "progress": False,
    }
    _experiment_tree(tmp_path, monkeypatch, "mini", root, [{"eval": stage}])
    return root


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_stopped_pipeline_stops_its_stage(tmp_path, monkeypatch, sig):
    _mini_experiment(tmp_path, monkeypatch, episodes=500)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "vla.cli", "pipeline", "experiment=mini"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.time() + 120
    stage: list[int] = []
    while time.time() < deadline and not stage and proc.poll() is None:
        stage = child_pids(proc.pid)
        time.sleep(0.1)
    assert stage, "the pipeline never started its stage process"
    time.sleep(2.0)  # let the stage get going
    os.kill(proc.pid, sig)
    rc = proc.wait(timeout=60)
    assert rc == (128 + sig if sig == signal.SIGTERM else -sig)
    t0 = time.time()
    while any(alive(p) for p in stage) and time.time() - t0 < 30:
        time.sleep(0.1)
    assert not any(alive(p) for p in stage), "the stage outlived its pipeline"


def test_expert_eval_experiment_runs_then_reuses(tmp_path, monkeypatch):
    root = _mini_experiment(tmp_path, monkeypatch)
    first = ok(vla("pipeline", "experiment=mini", "seed=1", timeout=600, cwd=ROOT))
    summary = json.loads((root / "pipeline.json").read_text())
    assert [s["action"] for s in summary["stages"]] == ["run"]
    metrics = json.loads((root / "eval" / "metrics.json").read_text())
    assert metrics["overall"]["episodes"] == 1
    assert json.loads((root / "eval" / "episodes.jsonl").read_text().splitlines()[0])["seed"] == 8
    assert "mini: success" in first.stdout and "pick_red_cup" in first.stdout
    ok(vla("pipeline", "experiment=mini", "seed=1", timeout=600, cwd=ROOT))
    again = json.loads((root / "pipeline.json").read_text())
    assert [s["action"] for s in again["stages"]] == ["reuse"]
    assert again["eval"] == summary["eval"]


def test_a_train_stage_with_nproc_runs_data_parallel(tmp_path_factory, tmp_path, monkeypatch):
    """``nproc: 2`` runs the train stage as two DDP processes (gloo, one thread each): the checkpoint
    records world size 2 and the effective batch is twice the per-process batch_size."""
    dataset = shared_dataset(tmp_path_factory, frames=[16, 20, 12], size=24)
    root = tmp_path / "exp"
    stage = {
        "policy": "tiny",
        "dataset": str(dataset),
        "out": "${root}/run",
        "steps": 2,
        "batch_size": 4,
        "chunk_size": 6,
        "policy.channels": [8, 16],
        "policy.hidden_dim": 64,
        "val_episodes": 1,
        "save_every": 0,
        "threads": 1,
        "progress": False,
        "wandb.mode": "disabled",
        "seed": 0,
        "nproc": 2,
    }
    _experiment_tree(tmp_path, monkeypatch, "ddp", root, [{"train": stage}])
    dry = ok(vla("pipeline", "experiment=ddp", "dry_run=true", timeout=120, cwd=ROOT))
    assert "torchrun --standalone --nproc_per_node=2 -m vla.cli train policy=tiny" in dry.stdout
    ok(vla("pipeline", "experiment=ddp", timeout=400, cwd=ROOT))
    summary = json.loads((root / "run" / "summary.json").read_text())
    assert summary["world_size"] == 2 and summary["effective_batch"] == 8 and summary["step"] == 2
    assert summary["ddp_max_param_divergence"] == 0.0


def _write_experiment(tmp_path, name: str, spec: dict) -> None:
    (tmp_path / "configs" / "experiment" / f"{name}.yaml").write_text(
        "# @package _global_\n" + yaml.safe_dump({"name": name, **spec}, sort_keys=False)
    )


def test_an_experiment_runs_what_it_needs_first_and_refuses_a_loop(tmp_path, monkeypatch):
    """``needs``: the needed experiment's pipeline runs first (with its ``only``), then this one's stages;
    a rerun reuses both; ``run_needs=false`` skips it; an unknown need or a loop of needs is one line."""
    base_root = _mini_experiment(tmp_path, monkeypatch)  # "mini": the expert's eval of one episode
    top_root = tmp_path / "top"
    stage = {"checkpoint": "expert", "task": "pick_blue_box", "episodes": 1, "seed": 9, "sim.image_size": 32}
    spec = {"root": str(top_root), "stages": [{"eval": {**stage, "out": "${root}/eval", "progress": False}}]}
    # "via" needs mini too: one command runs mini once, however many of its experiments need it
    via_spec = {
        "root": str(tmp_path / "via"),
        "stages": spec["stages"],
        "needs": [{"experiment": "mini", "only": ["eval"]}],
    }
    _write_experiment(tmp_path, "via", via_spec)
    needs = [{"experiment": "mini", "only": ["eval"]}, {"experiment": "via"}]
    _write_experiment(tmp_path, "top", {**spec, "needs": needs})
    dry = ok(vla("pipeline", "experiment=top", "dry_run=true", timeout=300, cwd=ROOT)).stdout
    assert "pipeline experiment=mini seed=0 'only=[eval]' dry_run=true" in dry
    assert not (base_root / "eval").exists()
    ok(vla("pipeline", "experiment=top", timeout=600, cwd=ROOT))
    assert json.loads((base_root / "eval" / "metrics.json").read_text())["overall"]["episodes"] == 1
    assert json.loads((top_root / "eval" / "metrics.json").read_text())["overall"]["episodes"] == 1
    top = json.loads((top_root / "pipeline.json").read_text())
    assert [(s["stage"], s["action"]) for s in top["stages"]] == [
        ("need:mini", "run"), ("need:via", "run"), ("1:eval", "run"),
    ]  # fmt: skip
    via = json.loads((tmp_path / "via" / "pipeline.json").read_text())
    assert [(s["stage"], s["action"]) for s in via["stages"]] == [("need:mini", "reuse"), ("1:eval", "run")]
    ok(vla("pipeline", "experiment=top", timeout=600, cwd=ROOT))
    assert [s["action"] for s in json.loads((base_root / "pipeline.json").read_text())["stages"]] == ["reuse"]
    again = json.loads((top_root / "pipeline.json").read_text())["stages"]
    assert [s["action"] for s in again] == ["run", "run", "reuse"]
    ok(vla("pipeline", "experiment=top", "run_needs=false", timeout=300, cwd=ROOT))
    assert [s["stage"] for s in json.loads((top_root / "pipeline.json").read_text())["stages"]] == ["1:eval"]
    # a loop of needs (loop_a -> loop_b -> loop_a) and an unknown need are refused in one line
    for name, other in (("loop_a", "loop_b"), ("loop_b", "loop_a")):
        _write_experiment(
            tmp_path, name, {**spec, "root": str(tmp_path / name), "needs": [{"experiment": other}]}
        )
    assert "experiment needs loop: loop_a -> loop_b -> loop_a" in one_error_line(
        vla("pipeline", "experiment=loop_a", timeout=300, cwd=ROOT)
    )
    _write_experiment(tmp_path, "orphan", {**spec, "needs": [{"experiment": "nowhere"}]})
    assert "names unknown experiment 'nowhere'" in one_error_line(
        vla("pipeline", "experiment=orphan", timeout=300, cwd=ROOT)
    )
