"""The node's ROS 2 parameters: every key of a scenario's controller
configuration (``config.<key>``, as ``asmc-sim --set config.<key>=…``)
and of its reference (``reference.<key>``), plus the node's own
(:data:`NODE`). Without ROS 2: plain values in, a :class:`Scenario` out.

A value ROS 2 parameters cannot hold (a list of tables, such as
``config.gain_modes``, or a list with an empty entry, such as
``config.max_weights``) is a string parameter holding its JSON. A YAML
params file nests the keys::

    asmc:
      ros__parameters:
        scenario: circle
        config:
          targets:
            fz_ref: -10.0
          gain_modes: '[{"mode": "fixed"}, {"mode": "fixed"}, {"mode": "fixed"}, {"mode": "fixed"}, {"mode": "fixed"}]'
        reference:
          radius: 0.05
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from asmc.sim.scenario import Scenario, ScenarioError

#: The node's own parameters and their defaults ("" or 0: from the
#: scenario's arm and controller).
NODE: dict[str, Any] = {
    # the shipped scenario (asmc-sim list) or a TOML file the controller,
    # its configuration, the reference and the default arm come from
    "scenario": "circle",
    # the arm: a URDF as a string (as robot_state_publisher's), or a file;
    # both empty: the scenario's arm's URDF
    "robot_description": "",
    "urdf_path": "",
    "base_link": "",
    "tip_link": "",
    # the wrist sensor's link (its frame is the wrench's): the load beyond it
    # and its mount to the tool come from the URDF
    "sensor_link": "ft_sensor",
    # the low-pass of the wrench pipeline, Hz (0: none, the sensor's own filter only)
    "wrench_cutoff_hz": 0.0,
    # stale-stream limits, s (0: one control period: a ros2_control system
    # publishes at 100 Hz or faster; set them for a slower one)
    "max_state_age": 0.0,
    "max_wrench_age": 0.0,
    # readings to tare over at activation (0: no tare; the wrench must be
    # the tool's already)
    "tare_ticks": 25,
    # the node's MCAP log ("" none)
    "log": "",
}


#: Parameters every ROS 2 node has (rclpy's own).
ROS = frozenset({"use_sim_time", "start_type_description_service"})


class ParameterError(ValueError):
    """A parameter that does not exist or has a bad value; the message names it."""


@dataclass(frozen=True)
class Declared:
    """A scenario's parameters: name → default, as ROS 2 can hold it."""

    defaults: dict[str, Any]
    #: Names whose value is JSON in a string.
    json: frozenset[str]


def flatten(table: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}.{key}"
        if isinstance(value, Mapping):
            out |= flatten(value, name)
        else:
            out[name] = value
    return out


def _representable(value: Any) -> bool:
    """Whether a ROS 2 parameter can hold `value` as it is."""
    if isinstance(value, bool | int | float | str):
        return True
    if isinstance(value, list) and value:
        kinds = {bool if isinstance(v, bool) else float if isinstance(v, int | float) else type(v) for v in value}
        return len(kinds) == 1 and kinds <= {bool, float, str}
    return False


def declared(scenario: Scenario) -> Declared:
    """Every parameter of `scenario` (its config and reference keys) and
    the node's own, with their values as defaults."""
    keys = flatten(scenario.controller_config().to_dict(), "config") | flatten(scenario.reference, "reference")
    defaults, as_json = dict(NODE), set()
    for name, value in keys.items():
        if _representable(value):
            defaults[name] = [float(v) for v in value] if _floats(value) else value
        else:
            defaults[name] = json.dumps(value)
            as_json.add(name)
    return Declared(defaults, frozenset(as_json))


def _floats(value: Any) -> bool:
    return isinstance(value, list) and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)


def scenario_from(values: Mapping[str, Any]) -> Scenario:
    """The scenario the parameters describe: `values["scenario"]` with
    every ``config.*`` and ``reference.*`` value that differs from its
    default applied. An unknown name or a bad value is a
    :class:`ParameterError` naming the parameter."""
    name = str(values.get("scenario", NODE["scenario"]))
    try:
        base = Scenario.load(name)
    except ScenarioError as e:
        raise ParameterError(f"scenario: {e}") from None
    known = declared(base)
    values = {k: v for k, v in values.items() if k not in ROS}
    unknown = sorted(set(values) - set(known.defaults))
    if unknown:
        raise ParameterError(f"{unknown[0]}: no such parameter (the node's: {', '.join(NODE)}; config.*, reference.*)")
    overrides = {}
    for key, value in values.items():
        if key in NODE or value == known.defaults[key]:
            continue
        if key in known.json:
            try:
                value = json.loads(value)
            except (TypeError, json.JSONDecodeError) as e:
                raise ParameterError(f"{key}: expected JSON, got {value!r} ({e})") from None
        overrides[key] = value
    try:
        return Scenario.load(name, overrides)
    except ScenarioError as e:
        raise ParameterError(str(e)) from None
