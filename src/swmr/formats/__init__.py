"""Data formats: the run log, TOML robots and parameters, URDF, ROS 2 bags and messages.

Each module is also importable by its short name, ``swmr.<name>``.
"""
