"""The front ends: the command line, comparisons, sweeps, plots, the FRC adapter and the
ROS 2 node.

Each module is also importable by its short name, ``swmr.<name>``.
"""
