"""``vla <stage> [overrides]``: one Hydra app per stage over ``configs/<stage>.yaml``.

Every stage module in :mod:`vla.stages` exposes ``SCHEMA`` (a dataclass, the typed config), ``HELP``
(one line) and ``run(cfg)``. Config and usage errors become one line on stderr and exit code 2.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys

# Stages in pipeline order. A stage is listed only when its module exists (no placeholders).
STAGES: dict[str, str] = {
    "collect": "vla.stages.collect",
    "convert": "vla.stages.convert",
    "train": "vla.stages.train",
    "grpo": "vla.stages.grpo",
    "eval": "vla.stages.eval",
    "render": "vla.stages.render",
    "average": "vla.stages.average",
    "pipeline": "vla.stages.pipeline",
}

_HYDRA_FLAGS_NO_COMPOSE = (
    "--help",
    "-h",
    "--hydra-help",
    "--info",
    "-i",
    "--version",
    "--shell-completion",
    "-sc",
)


def available_stages() -> dict[str, str]:
    return {name: mod for name, mod in STAGES.items() if importlib.util.find_spec(mod) is not None}


def _usage() -> str:
    lines = ["usage: vla <stage> [key=value ...] [--cfg job] [-m]", "", "stages:"]
    for name, mod in available_stages().items():
        help_line = _stage_help(mod)
        lines.append(f"  {name:<9} {help_line}")
    lines += [
        "",
        "Each stage is a Hydra app over configs/<stage>.yaml; `vla <stage> --help` shows its config.",
    ]
    return "\n".join(lines)


def _stage_help(mod: str) -> str:
    # Read HELP without importing the (possibly heavy) stage module.
    spec = importlib.util.find_spec(mod)
    if spec is None or spec.origin is None:
        return ""
    import ast

    tree = ast.parse(open(spec.origin, encoding="utf-8").read())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "HELP" for t in node.targets):
            if isinstance(node.value, ast.Constant):
                return str(node.value.value)
    return ""


def _fail(message: str) -> None:
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _first_of_sweeps(overrides: list[str]) -> list[str]:
    """For validation of a multirun: each sweep override reduced to its first value."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(overrides)
    out = []
    for ov in parsed:
        if ov.is_sweep_override():
            first = next(iter(ov.sweep_string_iterator()))
            out.append(f"{ov.get_key_element()}={first}")
        else:
            out.append(ov.input_line)
    return out


def hydra_error_line(ex: BaseException, stage: str) -> str:
    """One line for a Hydra composition error: unknown group option, unknown key, bad value."""
    import re

    from vla.config.structured import one_line

    text = str(ex)
    missing = re.search(r"Could not find '([^/']+)/([^']+)'", text)
    if missing:
        group, name = missing.groups()
        options = re.findall(r"^\t(\S+)$", text.split("Config search path")[0], flags=re.M)
        return f"unknown {group} {name!r}: choose one of {', '.join(options)} (configs/{group}/)"
    unknown = re.search(r"Could not override '([^']+)'", text)
    if unknown:
        return (
            f"unknown key {unknown.group(1)!r}: `vla {stage} --cfg job` lists the keys "
            "(use +key=value to add one)"
        )
    msg = one_line(ex)
    cause = ex.__cause__
    if cause is not None:
        msg += f": {one_line(cause)}"
    return msg


def validate(stage: str, schema: type, overrides: list[str], multirun: bool) -> None:
    """Compose the config once with Hydra's compose API and build its dataclass (any error: one line,
    exit 2)."""
    from vla.config import compose_stage
    from vla.errors import VLAError

    user = [o for o in overrides if not o.lstrip("+~").startswith(("hydra.", "hydra/"))]
    try:
        if multirun:
            user = _first_of_sweeps(user)
        compose_stage(stage, user)
    except VLAError as ex:
        _fail(str(ex))
    except Exception as ex:  # Hydra / OmegaConf composition errors
        _fail(hydra_error_line(ex, stage))


def run_stage(stage: str, argv: list[str]) -> None:
    import hydra
    from hydra.core.config_store import ConfigStore
    from omegaconf import DictConfig

    from vla.config import CONFIG_DIR, to_object
    from vla.errors import VLAError

    module = importlib.import_module(STAGES[stage])
    schema = module.SCHEMA
    ConfigStore.instance().store(name=f"{stage}_schema", node=schema)

    flags = [a for a in argv if a.startswith("-")]
    overrides = [a for a in argv if not a.startswith("-") and "=" in a]
    positional = [a for a in argv if not a.startswith("-") and "=" not in a]
    # `--cfg job` takes a value that is not an override.
    positional = [p for p in positional if p not in ("job", "hydra", "all")]
    if positional:
        _fail(
            f"unexpected argument {positional[0]!r}: overrides look like key=value (see `vla {stage} --help`)"
        )
    multirun = "-m" in flags or "--multirun" in flags
    if not any(f in _HYDRA_FLAGS_NO_COMPOSE for f in flags):
        validate(stage, schema, overrides, multirun)

    @hydra.main(config_path=str(CONFIG_DIR), config_name=stage, version_base=None)
    def _main(cfg: DictConfig):
        try:
            return module.run(to_object(cfg))
        except VLAError as ex:
            _fail(str(ex))
        except KeyboardInterrupt:
            print("interrupted", file=sys.stderr)
            raise SystemExit(130) from None

    sys.argv = [f"vla-{stage}", *argv]
    try:
        _main()
    except ValueError as ex:  # Hydra's own flag checks (e.g. --cfg together with -m)
        if "can be specified" in str(ex):
            _fail(f"{ex} (use `vla {stage} --cfg job key=value` without -m to print a config)")
        raise


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("LP_NUM_THREADS", "0")
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(_usage())
        return
    stage, rest = argv[0], argv[1:]
    stages = available_stages()
    if stage not in stages:
        _fail(f"unknown stage {stage!r}: choose one of {', '.join(stages)}")
    run_stage(stage, rest)


if __name__ == "__main__":
    main()
