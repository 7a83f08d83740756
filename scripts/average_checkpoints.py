"""Average the weights of one run's checkpoints (or of a start and its fine-tune) into one checkpoint.

``vla eval`` loads the result like any other checkpoint.

    .venv/bin/python scripts/average_checkpoints.py \\
        data/experiments/act_film_multi300_novae_18k/act_film/checkpoints/{009000,013500,018000} \\
        --out data/experiments/act_film_multi300_novae_18k/averaged

Checkpoint averaging as fairseq's ``average_checkpoints.py`` does it, or LAWA (the latest-weight average
of Kaddour 2022): a uniform mean of the floating-point weights of checkpoints saved along one run
(``vla.policies.average_checkpoints``). ``--weights`` gives a weighted mean instead, e.g. WiSE-FT
(Wortsman et al. 2022) of a start and its ``init_from`` fine-tune, ``--weights 0.5 0.5`` or ``0.7 0.3``.
The result goes to ``<out>/<step:06d>/``, where the step is the last checkpoint's unless ``--step`` names
one; its meta records ``averaged_from`` (and ``averaged_weights``). Then
``vla eval checkpoint=<out>/<step:06d>`` measures it. Exit code 2, with a one-line error, on a missing or
corrupt checkpoint, checkpoints of different policies (config, features or normalization), or an
existing output (``--overwrite`` replaces it).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from vla.errors import VLAError
from vla.policies import average_checkpoints, read_meta
from vla.policies.checkpoint import resolve_checkpoint_dir


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoints", type=Path, nargs="+", help="step dirs (or run dirs) of one run")
    p.add_argument("--out", type=Path, required=True, help="folder that receives <step:06d>/")
    p.add_argument(
        "--step", type=int, default=None, help="the step recorded (default: the last checkpoint's)"
    )
    p.add_argument(
        "--weights",
        type=float,
        nargs="+",
        default=None,
        help="one weight per checkpoint, scaled to sum to 1 (default: uniform); e.g. WiSE-FT's 1-alpha alpha",
    )
    p.add_argument("--overwrite", action="store_true", help="replace an existing <out>/<step:06d>/")
    args = p.parse_args(argv)
    try:
        dirs = [resolve_checkpoint_dir(c) for c in args.checkpoints]
        step = args.step if args.step is not None else int(read_meta(dirs[-1])["step"])
        written = average_checkpoints(
            dirs, args.out, step=step, overwrite=args.overwrite, weights=args.weights
        )
    except VLAError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    how = "mean" if args.weights is None else f"weighted mean ({', '.join(f'{w:g}' for w in args.weights)})"
    print(f"wrote {written} (the {how} of {len(dirs)} checkpoints: {', '.join(d.name for d in dirs)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
