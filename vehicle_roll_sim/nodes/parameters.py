"""Parameter descriptors and checks shared by the nodes.

Every vehicle parameter of :data:`~vehicle_roll_sim.physics.params.PARAMETER_SPECS` becomes a ROS
parameter of type double with its description (and unit) and a ``FloatingPointRange``
of its allowed range; the nodes validate the combination (e.g. ``cg_to_front_axle <
wheelbase``) by constructing :class:`~vehicle_roll_sim.physics.params.VehicleParameters`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from vehicle_roll_sim.physics.params import PARAMETER_SPECS, VehicleParameters


def double_descriptor(description: str, minimum: float, maximum: float, *,
                      read_only: bool = False) -> ParameterDescriptor:
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_DOUBLE, description=description, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=float(minimum),
                                                 to_value=float(maximum), step=0.0)])


def integer_descriptor(description: str, minimum: int, maximum: int, *,
                       read_only: bool = False) -> ParameterDescriptor:
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_INTEGER, description=description, read_only=read_only,
        integer_range=[IntegerRange(from_value=int(minimum), to_value=int(maximum), step=1)])


def string_descriptor(description: str, *, read_only: bool = False,
                      choices: tuple[str, ...] = ()) -> ParameterDescriptor:
    constraints = f"one of: {', '.join(choices)}" if choices else ""
    return ParameterDescriptor(type=ParameterType.PARAMETER_STRING, description=description,
                               read_only=read_only, additional_constraints=constraints)


def bool_descriptor(description: str, *, read_only: bool = False) -> ParameterDescriptor:
    return ParameterDescriptor(type=ParameterType.PARAMETER_BOOL, description=description,
                               read_only=read_only)


def string_array_descriptor(description: str, *,
                            read_only: bool = False) -> ParameterDescriptor:
    return ParameterDescriptor(type=ParameterType.PARAMETER_STRING_ARRAY,
                               description=description, read_only=read_only)


def vehicle_descriptor(name: str) -> ParameterDescriptor:
    spec = PARAMETER_SPECS[name]
    return double_descriptor(f"{spec.description} [{spec.unit}]", spec.minimum, spec.maximum)


def declare_vehicle_parameters(node: Node, defaults: VehicleParameters) -> dict[str, float]:
    """Declare every vehicle parameter (overridable from a parameter file); return the
    values in force."""
    values: dict[str, float] = {}
    for name in PARAMETER_SPECS:
        param: Parameter = node.declare_parameter(
            name, float(getattr(defaults, name)), vehicle_descriptor(name))
        values[name] = float(param.value)
    return values


def check_vehicle(values: Mapping[str, float]) -> VehicleParameters:
    """VehicleParameters from a complete name -> value mapping; ParameterError naming the
    parameter and its range otherwise."""
    floats: dict[str, Any] = {name: float(value) for name, value in values.items()}
    return VehicleParameters(**floats)


def refuse(reason: str) -> SetParametersResult:
    return SetParametersResult(successful=False, reason=reason)


def accept() -> SetParametersResult:
    return SetParametersResult(successful=True)


def values_of(parameters: list[Any]) -> dict[str, Any]:
    return {p.name: p.value for p in parameters}
