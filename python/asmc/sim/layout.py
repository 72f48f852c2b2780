"""A Foxglove layout for the logs :func:`asmc.sim.run` records: a 3-D panel
(the arm from `/tf`, the plate and obstacles from `/scene`, the measured and
reference tool poses), plots of Fz with its reference, Fx and Fy with their
limits (`/asmc/targets`), σ and φ of the level-1 rows, the adaptive weights
and the effective gains W̄u⁺, and the `/log` panel (events and faults).

Every recorded run writes it beside its log (``RUN.layout.json``);
``asmc-sim layout [-o FILE]`` writes it alone. In Foxglove: *Layouts →
Import from file*, then open the ``.mcap``. :func:`paths` lists every
message path the layout plots, so a test can check each against a log.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from asmc.sim.metrics import ROWS

#: Wrench and target paths per plot, and their titles.
_FORCE_PLOTS = {
    "Plot!fz": ("Fz and Fz,ref (N; environment on tool: pressing is < 0)", ["/wrench.fz", "/asmc/targets.fz_ref"]),
    "Plot!fx": ("Fx and ±Fx,max (N)", ["/wrench.fx", "/asmc/targets.fx_max", "/asmc/targets.fx_min"]),
    "Plot!fy": ("Fy and ±Fy,max (N)", ["/wrench.fy", "/asmc/targets.fy_max", "/asmc/targets.fy_min"]),
}
_ROW_PLOTS = {
    "Plot!sigma": ("σ of the level-1 rows (N, N·m; an inequality holds while σ ≤ 0)", "/asmc/sigma"),
    "Plot!phi": ("φ = σ + K σ̇ (the switching function)", "/asmc/phi"),
    "Plot!weights": ("adaptive weights W̄", "/asmc/gains.weights"),
    "Plot!gains": ("effective switching gains W̄u⁺", "/asmc/gains.effective"),
}


def _plot(title: str, values: list[str]) -> dict[str, Any]:
    return {
        "title": title,
        "paths": [{"value": v, "enabled": True, "timestampMethod": "receiveTime"} for v in values],
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "showLegend": True,
        "legendDisplay": "floating",
        "isSynced": True,
        "xAxisVal": "timestamp",
    }


def layout() -> dict[str, Any]:
    """The layout, as Foxglove's layout JSON."""
    config: dict[str, Any] = {
        "3D!arm": {
            "followTf": "tool_tip",
            "followMode": "follow-position",
            "cameraState": {
                "distance": 1.6,
                "perspective": True,
                "phi": 55.0,
                "thetaOffset": 135.0,
                "targetOffset": [0.0, 0.0, 0.0],
                "fovy": 45.0,
                "near": 0.01,
                "far": 100.0,
            },
            "scene": {"transforms": {"showLabel": False, "axisScale": 0.4}},
            "transforms": {},
            "topics": {
                "/scene": {"visible": True},
                "/pose": {"visible": True},
                "/reference": {"visible": True},
            },
            "layers": {"grid": {"layerId": "foxglove.Grid", "visible": True, "frameLocked": True, "size": 2}},
        },
        "RosOut!log": {"searchTerms": [], "minLogLevel": 1},
    }
    for key, (title, values) in _FORCE_PLOTS.items():
        config[key] = _plot(title, values)
    for key, (title, topic) in _ROW_PLOTS.items():
        config[key] = _plot(title, [f"{topic}.{r}" for r in ROWS])
    column = {
        "direction": "column",
        "first": "Plot!fz",
        "second": {
            "direction": "column",
            "first": "Plot!fx",
            "second": "Plot!fy",
            "splitPercentage": 50,
        },
        "splitPercentage": 34,
    }
    rows = {
        "direction": "column",
        "first": {"direction": "row", "first": "Plot!sigma", "second": "Plot!phi"},
        "second": {"direction": "row", "first": "Plot!weights", "second": "Plot!gains"},
    }
    return {
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0},
        "layout": {
            "direction": "row",
            "first": {"direction": "column", "first": "3D!arm", "second": "RosOut!log", "splitPercentage": 70},
            "second": {"direction": "column", "first": column, "second": rows, "splitPercentage": 55},
            "splitPercentage": 40,
        },
    }


def paths(d: dict[str, Any] | None = None) -> list[str]:
    """Every message path the layout's plots read (`/topic.field.field`)."""
    d = layout() if d is None else d
    return [p["value"] for c in d["configById"].values() for p in c.get("paths", [])]


def topics(d: dict[str, Any] | None = None) -> list[str]:
    """Every topic the layout shows: the plots' and the 3-D panel's."""
    d = layout() if d is None else d
    shown = {p.split(".", 1)[0] for p in paths(d)}
    for c in d["configById"].values():
        shown |= set(c.get("topics", {}))
    return sorted(shown | {"/tf", "/log"})


def write(path: str | Path) -> Path:
    """Write the layout to `path` (JSON); returns the path."""
    p = Path(path)
    p.write_text(json.dumps(layout(), indent=2, ensure_ascii=False) + "\n")
    return p
