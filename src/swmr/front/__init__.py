"""The front ends: the command line, comparisons, sweeps, plots, the FRC adapter and the
ROS 2 node.
"""

__all__: list[str] = []  # the modules are imported by their full names
