"""`swmr config`: a controller configuration as TOML."""

from __future__ import annotations

import sys

from ...core.params import PRESETS as PARAM_PRESETS
from ...formats.io import params_to_toml
from ..compare import preset
from .common import EXIT_OK

__all__ = ["add_parser", "cmd_config"]


def add_parser(sub) -> None:
    k = sub.add_parser("config", help="print the controller configuration as TOML",
                       description="Print a controller configuration (defaults: the paper's Table I) "
                       "as TOML with units, to edit and pass with --config.")
    k.add_argument("--dump", action="store_true", help="print the configuration (the default action)")
    k.add_argument("--preset", "--config", dest="preset", choices=PARAM_PRESETS,
                   default="paper", help="configuration to print (default: paper)")
    k.set_defaults(func=cmd_config)


def cmd_config(args) -> int:
    sys.stdout.write(params_to_toml(preset(args.preset), header=f"preset: {args.preset}",
                                    preset=args.preset))
    return EXIT_OK

