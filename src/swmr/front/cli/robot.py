"""`swmr robot export` and `swmr robot check`: robot model files."""

from __future__ import annotations

import json
import sys

from ...core.robots import PRESETS
from ...formats.io import robot_to_toml
from .common import EXIT_OK, model_from
from .options import add_urdf_options
from .outputs import out_file, write_text_output

__all__ = ["add_parser", "cmd_robot_check", "cmd_robot_export"]


def add_parser(sub) -> None:
    r = sub.add_parser("robot", help="export or check robot model files")
    rs = r.add_subparsers(dest="robot_command", metavar="ACTION")
    rs.required = True
    e = rs.add_parser("export", help="write a preset as TOML")
    e.add_argument("preset", choices=sorted(PRESETS))
    e.add_argument("-o", "--output", metavar="FILE", help="file to write (default: stdout)")
    e.set_defaults(func=cmd_robot_export)
    c = rs.add_parser("check", help="validate a robot file (TOML or URDF) and print its summary")
    c.add_argument("file", metavar="ROBOT.toml|ROBOT.urdf")
    c.add_argument("--toml", action="store_true", help="print the model as TOML instead of JSON")
    add_urdf_options(c)
    c.set_defaults(func=cmd_robot_check)


def cmd_robot_export(args) -> int:
    if args.output:
        out_file(args.output, "--output")
    write_text_output(args, robot_to_toml(PRESETS[args.preset]()))
    return EXIT_OK


def cmd_robot_check(args) -> int:
    model, joints = model_from(args.file, args, with_joint_map=True)
    if args.toml:  # with the [joints] table when the joints are not as the model's
        sys.stdout.write(robot_to_toml(model, joints))
        return EXIT_OK
    # Strict JSON: a limit the robot does not have (inf) is omitted, as in the TOML file, so
    # RobotModel.from_dict(d without "min_hip_distance") gives the model back.
    d = {**model.to_dict(), "min_hip_distance": model.min_hip_distance}
    print(json.dumps(d, indent=2, allow_nan=False))
    return EXIT_OK

