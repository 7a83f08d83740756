"""Which randomization factor do an eval's failures follow? Success by quartile of each sampled factor.

    .venv/bin/python scripts/eval_factors.py \
        data/experiments/act_film_multi300_more/eval/randomized_ensemble0.1

Each episode's scene is drawn again from its seed with the eval's own condition (``metrics.json``'s
``config.condition``; ``vla.eval.compare.scene``), exactly as ``G1TableEnv.reset`` drew it, so nothing has
to be logged at eval time.
For each factor the episodes are split at its quartiles and the success rate of each quarter is printed:
the target object's offset from its nominal spot (``offset`` = max(|dx|, |dy|), and ``dx``, ``dy``, world
frame, metres), its absolute spot (``x``, ``y``, metres), its hue rotation (absolute, degrees), the key
light (``diffuse``, ``ambient``, absolute ``azimuth`` and ``elevation``, degrees) and the largest camera
rotation offset of each camera (degrees). A factor the policy ignores shows about the overall rate in
every quarter.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from _benchenv import setup, usage_error

setup()

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from vla.errors import ConfigError, DataError  # noqa: E402
from vla.eval.compare import load_runs, scene, target_offset  # noqa: E402
from vla.sim import objects as obj  # noqa: E402


def factors(record: dict, target: str) -> dict[str, float]:
    """The factors of one sampled scene (``randomization.sample``'s record) for its target object."""
    o = record["objects"][target]
    dx, dy = np.subtract(o["xy"], obj.OBJECT_BY_NAME[target].nominal_xy)
    light = record["light"]
    return {
        "offset (m)": target_offset(record, target),
        "dx (m)": float(dx),
        "dy (m)": float(dy),
        "x (m)": float(o["xy"][0]),
        "y (m)": float(o["xy"][1]),
        "|hue| (deg)": abs(o["hue_offset_deg"]),
        "diffuse": light["diffuse"],
        "ambient": light["ambient"],
        "|azimuth| (deg)": abs(light["azimuth_deg"]),
        "elevation (deg)": light["elevation_deg"],
        **{f"{c} rot (deg)": float(np.abs(v["rot_deg"]).max()) for c, v in record["cameras"].items()},
    }


def main(argv: list[str]) -> None:
    if len(argv) != 1:
        usage_error("usage: scripts/eval_factors.py <eval out dir with metrics.json and episodes.jsonl>")
    out = Path(argv[0])
    try:
        ((_, condition, records),) = load_runs([out])
    except (DataError, ConfigError) as e:
        usage_error(str(e))
    ok = np.array([r.success for r in records])
    feats = [factors(scene(r, condition), r.stats["target"]) for r in records]
    table = Table(
        title=f"{out}: {ok.sum()}/{len(ok)} ({ok.mean():.1%}), condition {condition.name}, success by quarter"
    )
    table.add_column("factor")
    for q in ("1st", "2nd", "3rd", "4th"):
        table.add_column(f"{q} quarter: range, success")
    for name in feats[0]:
        v = np.array([f[name] for f in feats])
        edges = np.quantile(v, [0.0, 0.25, 0.5, 0.75, 1.0])
        quarter = np.digitize(v, edges[1:-1])
        cells = [
            f"{edges[i]:.3g}..{edges[i + 1]:.3g}: {ok[quarter == i].mean():.2f} ({(quarter == i).sum()})"
            for i in range(4)
        ]
        table.add_row(name, *cells)
    Console(width=160).print(table)


if __name__ == "__main__":
    main(sys.argv[1:])
