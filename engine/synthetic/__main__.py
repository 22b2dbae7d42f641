"""Command line: ``python3 -m riverflow.engine.synthetic --preset moderate --seed 1 --output DIR``.

Runs the same engine as riverflow:syntheticsurvey. ``--set name=value``
(repeatable) overrides any survey option, e.g. ``--set duration=2``.
"""

import argparse
import sys

from ..errors import Cancelled, RiverFlowError
from ..progress import printing_progress
from .presets import PRESETS, randomised_appearance
from .survey import create_survey


def _value(text):
    parts = text.split(",")
    try:
        nums = [float(p) for p in parts]
        return tuple(nums) if len(nums) > 1 else nums[0]
    except ValueError:
        if text.lower() in ("true", "false"):
            return text.lower() == "true"
        return text


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m riverflow.engine.synthetic",
                                 description="Write a synthetic river survey with exact ground truth.")
    ap.add_argument("--preset", default="moderate", choices=list(PRESETS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--output", required=True, help="survey folder (new, empty, or an earlier survey)")
    ap.add_argument("--randomise", action="store_true",
                    help="random appearance from the seed (domain randomisation for training data)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override a survey option (see survey.json 'parameters')")
    args = ap.parse_args(argv)
    overrides = randomised_appearance(args.seed, args.preset) if args.randomise else {}
    for item in args.set:
        if "=" not in item:
            ap.error(f"--set {item}: expected NAME=VALUE")
        k, v = item.split("=", 1)
        overrides[k.strip()] = _value(v.strip())
    try:
        files = create_survey(args.output, args.preset, args.seed, progress=printing_progress(), **overrides)
    except (RiverFlowError, Cancelled) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    print(files.folder)
    return 0


if __name__ == "__main__":
    sys.exit(main())
