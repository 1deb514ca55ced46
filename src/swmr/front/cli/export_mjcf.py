"""`swmr export-mjcf`: the MuJoCo model (MJCF) of a robot."""

from __future__ import annotations

from pathlib import Path

from ...core.errors import ConfigError
from ...core.robots import PRESETS
from .common import EXIT_OK, model_from
from .options import add_urdf_options
from .outputs import out_file, write_text_output

__all__ = ["add_parser", "cmd_export_mjcf"]


def add_parser(sub) -> None:
    x = sub.add_parser("export-mjcf", help="write the MuJoCo model (MJCF) of a robot",
                       description="Write the MJCF model swmr's MuJoCo plant uses for a robot "
                       "(chassis, steer and drive hinges, velocity servos), for your own scenes.")
    x.add_argument("robot", metavar="ROBOT.toml|PRESET", help="robot TOML file or preset name")
    x.add_argument("-o", "--output", metavar="FILE", help="file to write (default: stdout)")
    add_urdf_options(x)
    x.set_defaults(func=cmd_export_mjcf)


def cmd_export_mjcf(args) -> int:
    from ...simulation.mjsim import robot_to_mjcf

    if args.output:
        out_file(args.output, "--output")
    if args.robot in PRESETS:
        model = PRESETS[args.robot]()
    elif not Path(args.robot).exists():
        raise ConfigError(f"export-mjcf: {args.robot!r} is neither a preset ({', '.join(sorted(PRESETS))}) "
                          "nor an existing robot file (TOML or URDF)")
    else:
        model = model_from(args.robot, args)
    write_text_output(args, robot_to_mjcf(model))
    return EXIT_OK

