"""Write the raw (not averaged) weights of an ``ema=true`` checkpoint as a checkpoint of their own.

    .venv/bin/python scripts/unaveraged.py \\
        data/experiments/tiny_film_multi300_lr1e3_ema/tiny_tokens_film/checkpoints/018000 \\
        data/experiments/tiny_film_multi300_lr1e3_ema/unaveraged

An ``ema=true`` run's checkpoint holds the averaged weights (what eval loads) and, in its train state,
the optimizer's own weights (kept for resume). This writes the latter to ``<out>/<step:06d>/``
(``vla.policies.unaveraged_checkpoint``), so that ``vla eval checkpoint=<out>/<step:06d>`` measures the
run without the averaging: the EMA ablation without training twice. Exit code 2 on a checkpoint trained
without EMA, a missing one, or an existing output (``--overwrite`` replaces it).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from vla.errors import VLAError
from vla.policies.checkpoint import resolve_checkpoint_dir, unaveraged_checkpoint


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoint", type=Path, help="an ema=true checkpoint (step dir or run dir)")
    p.add_argument("out", type=Path, help="folder that receives <step:06d>/")
    p.add_argument("--overwrite", action="store_true", help="replace an existing <out>/<step:06d>/")
    args = p.parse_args(argv)
    try:
        src = resolve_checkpoint_dir(args.checkpoint)
        written = unaveraged_checkpoint(src, args.out, overwrite=args.overwrite)
    except VLAError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {written} (the unaveraged weights of {src})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
