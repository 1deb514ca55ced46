"""The simulation harness: plants (ideal, first-order lag, MuJoCo), trajectories, the closed
loop, its metrics, and the peer controllers compared with the ICR controller.

Each module is also importable by its short name, ``swmr.<name>``.
"""

from .sensors import SensedPlant, SensorModel, load_sensors

__all__ = ["SensedPlant", "SensorModel", "load_sensors"]
