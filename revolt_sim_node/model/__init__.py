"""Pure physics of ReVolt + knuckle-boom crane + wire + spreader (no rclpy).

>>> from revolt_sim_node.model import load_params, ShipCraneModel, Simulation
>>> sim = Simulation(load_params())
>>> sim.step(joint_rates=[0.05, 0.0, 0.0], winch_speed=0.0)
"""
from .params import ModelParams, ParameterError, compute_substeps, load_params
from .ship_crane import ShipCraneModel, pack_parameters
from .simulation import (THESIS_START_JOINTS, Equilibrium, Simulation, SimulationDiverged,
                         static_equilibrium)

__all__ = [
    "ModelParams", "ParameterError", "compute_substeps", "load_params", "ShipCraneModel",
    "pack_parameters", "Simulation", "SimulationDiverged", "THESIS_START_JOINTS",
    "Equilibrium", "static_equilibrium",
]
