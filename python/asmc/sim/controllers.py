"""The controllers a scenario can run, by name: one registry instead of
string branches. Each entry says which configuration and controller classes
of :mod:`asmc` it is, its presets, and whether it is a sliding-mode law
(σ, φ and adaptive weights W̄ mean something in its logs).

A new controller is a class pair in the bindings (both through the core's
``Controller`` trait) and one entry here; scenarios name it with
``controller = "NAME"``.

Example::

    from asmc.sim import controllers

    kind = controllers.get("cac")
    config = kind.preset("paper")
    ctl = kind.build(chain, config)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import asmc


class UnknownController(ValueError):
    """A controller name that is not in the registry."""


@dataclass(frozen=True)
class ControllerKind:
    """One controller of the registry."""

    #: The name scenarios use.
    name: str
    #: What it is, for listings.
    title: str
    #: Its configuration class (``asmc.AsmcConfig``, …) and controller class.
    config: type[asmc.AsmcConfig] | type[asmc.AdmittanceConfig]
    controller: type[asmc.Asmc] | type[asmc.Admittance]
    #: The configuration presets (static methods of `config`), the default first.
    presets: tuple[str, ...]
    #: A sliding-mode law: its σ, φ and weights W̄ are worth plotting.
    sliding_mode: bool

    def preset(self, name: str | None = None) -> Any:
        """A fresh configuration from preset `name` (default: the first)."""
        name = name or self.presets[0]
        if name not in self.presets:
            raise ValueError(f"{self.name} has presets {', '.join(self.presets)}, not {name!r}")
        return getattr(self.config, name)()

    def build(self, chain: asmc.Chain, config: Any) -> Any:
        """The controller for `chain` with `config`."""
        return self.controller(chain, config)


#: Every controller, by the name a scenario gives.
REGISTRY: dict[str, ControllerKind] = {
    k.name: k
    for k in (
        ControllerKind(
            "asmc",
            "adaptive sliding-mode control (§3–4)",
            asmc.AsmcConfig,
            asmc.Asmc,
            tuple(asmc.AsmcConfig.PRESETS),
            True,
        ),
        ControllerKind(
            "cac", "classical admittance control (§5)", asmc.AdmittanceConfig, asmc.Admittance, ("paper",), False
        ),
    )
}


def names() -> tuple[str, ...]:
    """The registered names."""
    return tuple(REGISTRY)


def get(name: str) -> ControllerKind:
    """The controller registered as `name`."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise UnknownController(f"no controller {name!r} (known: {', '.join(REGISTRY)})") from None


def sliding_mode(name: str) -> bool:
    """Whether the controller `name` (of a scenario or a log) is a
    sliding-mode law, with σ, φ and W̄ worth showing; an unknown name (a
    log from elsewhere) counts as one."""
    kind = REGISTRY.get(name)
    return kind.sliding_mode if kind is not None else True
