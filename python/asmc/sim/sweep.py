"""Parameter sweeps: one scenario run over a grid of settings, random draws
and seeds, on local processes or a Ray cluster, into one table.

Any key that ``--set`` accepts can be swept: top-level scenario keys
(``duration``, ``controller``), ``config.*`` (``config.tracking.kv``,
``config.weights[3]``, ``config.weights[3,4]`` for both at once,
``config.gain_modes[3].window``), ``scene.*`` (``scene.servo_kp[6]``),
``sensor.*``, ``reference.*``, keyframe fields (``obstacle[0].path[1].t``),
and ``scenario`` itself (one sweep over several scenarios). Every run of a sweep is built and checked
before the first one starts: a bad key or value raises
:class:`~asmc.sim.scenario.ScenarioError` naming it.

Example::

    from asmc.sim import sweep

    table = sweep(
        "circle",
        grid={"scene.friction": [0.1, 0.3], "config.tracking.kv": [2.0, 4.0]},
        overrides={"duration": 5.0},
        out="sweeps/friction",
    )
    print(table[["scene.friction", "config.tracking.kv", "tracking_rms"]])

A sweep file (TOML; ``asmc-sim sweep FILE`` runs it, shipped ones live in
``asmc/sim/scenarios/sweeps/``) says the same::

    scenario = "obstacle-mid"   # a scenario name, or a file beside this one
    description = "…"
    seeds = 3                   # each point with seeds s, s+1, s+2 (s: the scenario's)
    samples = 20                # random draws of the [random] keys
    draw_seed = 0               # the draws' own seed
    record = "faulted"          # keep the runs' MCAP logs: "none", "faulted", "all"
    plot = ["max_abs_fy", "tracking_rms"]   # metrics in the figure

    [set]                       # the same for every run (as --set)
    duration = 30.0

    [grid]                      # every combination of these
    "scene.obstacle_stiffness" = [500.0, 1000.0, 2000.0]
    "config.weights[4]" = [0.069, 0.165]

    [random]                    # uniform in [lo, hi]; "log": log-uniform
    "scene.friction" = [0.1, 0.5]
    "scene.obstacle_damping" = [10.0, 100.0, "log"]

The runs are grid points × draws × seeds. What a sweep writes to its
directory:

- ``results.csv`` (and ``results.parquet`` where pyarrow is installed):
  one row per run, in run order — ``run`` (its index), ``id`` (a hash of
  the run's resolved scenario and the asmc version), the swept keys, ``seed``, ``faulted`` and
  the first ``fault``, ``error`` (a run that raised), ``task_time`` (s of
  wall time in the worker) and every metric of the run's JSON, nested ones
  flattened with dots (``final_weights.y``). ``pandas.read_csv`` reads it.
- ``sweep.png``: the plotted metrics against the swept keys
  (:mod:`asmc.sim.plots`); ``sweep.json``: the sweep as run.
- ``runs/ID.json``: each finished run's outcome, written as it finishes,
  and ``runs/ID.mcap`` where the run's log was kept (``record``).

Running the same sweep into the same directory again skips the runs that
finished (a faulted run has finished; one that raised is run again). On
Ctrl-C the finished runs are kept and the table and figure are written
from them.

Runs are deterministic for a seed, so a sweep gives the same table (but
for the timing columns, :data:`TIMING`) on any backend.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from asmc.sim.backends import Outcome, Task, run_tasks
from asmc.sim.scenario import SCENARIOS, Scenario, ScenarioError, parse_value, split_key

if TYPE_CHECKING:
    import pandas as pd

#: The sweeps shipped with the package.
SWEEPS = SCENARIOS / "sweeps"
#: Which runs keep their MCAP log.
RECORD = ("none", "faulted", "all")
#: The metrics plotted when a sweep names none.
DEFAULT_PLOT = ("fz_error_rms", "max_abs_fx", "max_abs_fy", "tracking_rms")
#: Columns that measure the machine, not the run: they differ between two
#: runs of the same sweep.
TIMING = ("task_time", "wall_time", "real_time_factor")

_KEYS = {"scenario", "description", "seeds", "samples", "draw_seed", "record", "plot", "set", "grid", "random"}


@dataclass(frozen=True)
class Run:
    """One run of a sweep: its place, the swept keys' values and the
    scenario they resolve to."""

    index: int
    settings: dict[str, Any]
    seed: int
    scenario: Scenario

    @property
    def id(self) -> str:
        """A hash of the resolved scenario and of this package's version:
        the same run in another sweep (or after a change elsewhere in the
        sweep) has the same id, and another version of asmc runs it anew.
        (Code changed without a new version is not seen: sweep a working
        copy into a fresh directory.)"""
        data = json.dumps(
            {"name": self.scenario.name, "asmc": _version(), **self.scenario.to_dict()}, sort_keys=True, default=str
        )
        return hashlib.sha256(data.encode()).hexdigest()[:16]


@dataclass
class Sweep:
    """A sweep: a scenario, what to vary, and what to keep (see the module
    docs for the file keys; the fields are the same)."""

    scenario: str
    name: str = ""
    description: str = ""
    #: Key → the values to run; every combination of the keys.
    grid: dict[str, list[Any]] = field(default_factory=dict)
    #: Key → (lo, hi, "linear" | "log"): `samples` random draws.
    random: dict[str, tuple[float, float, str]] = field(default_factory=dict)
    samples: int = 0
    #: Seeds per point: the scenario's seed s, s + 1, …
    seeds: int = 1
    draw_seed: int = 0
    #: Overrides for every run, as ``--set``.
    overrides: dict[str, Any] = field(default_factory=dict)
    record: str = "none"
    plot: list[str] = field(default_factory=lambda: list(DEFAULT_PLOT))
    #: Where a scenario file named relatively is looked for.
    base: Path | None = None

    # ---------------------------------------------------------------- loading

    @classmethod
    def load(cls, name_or_path: str | Path) -> Sweep:
        """A shipped sweep by name, a sweep file, or a scenario (name or
        file) to sweep with nothing varied yet."""
        path = _find(name_or_path)
        if path is None:
            s = Scenario.load(name_or_path)  # raises naming it if it is neither
            return cls(scenario=str(name_or_path), name=s.name)
        try:
            data = tomllib.loads(path.read_text())
        except tomllib.TOMLDecodeError as e:
            raise ScenarioError(f"{path}: not valid TOML: {e}") from None
        return cls.from_dict(path.stem, data, base=path.parent)

    @classmethod
    def from_dict(cls, name: str, data: Mapping[str, Any], base: Path | None = None) -> Sweep:
        """A sweep given as a dict (a parsed sweep file)."""
        unknown = sorted(set(data) - _KEYS)
        if unknown:
            raise ScenarioError(f"{name}: unknown sweep key `{unknown[0]}` (known: {', '.join(sorted(_KEYS))})")
        if not isinstance(data.get("scenario"), str):
            raise ScenarioError(f"{name}: scenario: expected a scenario name or file")
        sw = cls(scenario=data["scenario"], name=name, base=base)
        sw.description = str(data.get("description", ""))
        for key in ("seeds", "samples", "draw_seed"):
            if key in data:
                setattr(sw, key, data[key])
        sw.record = data.get("record", sw.record)
        sw.plot = data.get("plot", sw.plot)
        sw.overrides = dict(_mapping(data, "set"))
        sw.grid = dict(_mapping(data, "grid"))
        sw.random = {k: _draw_range(k, v) for k, v in _mapping(data, "random").items()}
        sw.validate()
        return sw

    def extend(
        self,
        grid: Mapping[str, Sequence[Any]] | None = None,
        random: Mapping[str, Sequence[Any]] | None = None,
        overrides: Mapping[str, Any] | None = None,
        **fields: Any,
    ) -> Sweep:
        """A copy with more keys varied or set, and fields replaced (those
        given as None are left as they are)."""
        sw = dataclasses.replace(self, **{k: v for k, v in fields.items() if v is not None})
        for key, values in (grid or {}).items():
            if isinstance(values, str) or not isinstance(values, Sequence):
                raise ScenarioError(f"--grid {key}: expected a non-empty list of values, got {values!r}")
        sw.grid = self.grid | {k: list(v) for k, v in (grid or {}).items()}
        sw.random = self.random | {k: _draw_range(k, v) for k, v in (random or {}).items()}
        sw.overrides = self.overrides | dict(overrides or {})
        sw.validate()
        return sw

    def validate(self) -> None:
        """The sweep's own fields (the runs are checked by :meth:`runs`)."""
        for key in ("seeds", "samples", "draw_seed"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < (1 if key == "seeds" else 0):
                least = 1 if key == "seeds" else 0
                raise ScenarioError(f"{self.name}: {key}: expected an integer ≥ {least}, got {value!r}")
        if self.record not in RECORD:
            raise ScenarioError(f"{self.name}: record: expected one of {', '.join(RECORD)}, got {self.record!r}")
        if not isinstance(self.plot, list) or not all(isinstance(m, str) for m in self.plot):
            raise ScenarioError(f"{self.name}: plot: expected a list of metric names, got {self.plot!r}")
        for m in self.plot:
            if not is_metric(m):
                raise ScenarioError(f"{self.name}: plot: unknown metric `{m}` (known: {', '.join(metric_names())})")
        for key, values in self.grid.items():
            split_key(key)
            if not isinstance(values, list) or not values:
                raise ScenarioError(f"--grid {key}: expected a non-empty list of values, got {values!r}")
        if self.random and self.samples == 0:
            raise ScenarioError(f"--random {next(iter(self.random))}: random draws need --samples N (N ≥ 1)")
        if self.samples and not self.random:
            raise ScenarioError("--samples: there is no --random key to draw")
        both = sorted(set(self.grid) & set(self.random))
        if both:
            raise ScenarioError(f"{both[0]}: both in the grid and drawn at random")
        if "seed" in self.grid or "seed" in self.random:
            if self.seeds != 1:
                raise ScenarioError("seed: swept as a key and by --seeds at once")

    # ---------------------------------------------------------------- the runs

    def varied(self) -> list[str]:
        """The swept keys, in column order (``seed`` is its own column)."""
        return [k for k in (*self.grid, *self.random) if k != "seed"]

    def points(self) -> list[dict[str, Any]]:
        """The settings of each run but its seed: grid × draws."""
        grid = [dict(zip(self.grid, combo, strict=True)) for combo in itertools.product(*self.grid.values())]
        if not self.random:
            return grid
        rng = np.random.default_rng(self.draw_seed)
        draws = []
        for _ in range(self.samples):
            draws.append({k: _draw(rng, *r) for k, r in self.random.items()})
        return [g | d for g in grid for d in draws]

    def runs(self) -> list[Run]:
        """Every run, each scenario loaded and checked (raises
        :class:`ScenarioError` naming the key before anything runs).
        ``scenario`` itself may be a grid key: one sweep over several
        scenarios, each with the same settings."""
        out: list[Run] = []
        seeds: dict[str, int] = {}
        for point in self.points():
            scenario = self._scenario_path(str(point.get("scenario", self.scenario)))
            settings = {k: v for k, v in point.items() if k not in ("scenario", "seed")}
            if str(scenario) not in seeds:
                seeds[str(scenario)] = Scenario.load(scenario, self.overrides | settings).seed
            base_seed = int(point.get("seed", seeds[str(scenario)]))
            for k in range(self.seeds):
                seed = base_seed + k
                try:
                    s = Scenario.load(scenario, self.overrides | settings | {"seed": seed})
                except ScenarioError as e:
                    where = ", ".join(f"{k}={_show(v)}" for k, v in point.items())
                    raise ScenarioError(f"{e} (in the run with {where})" if where else str(e)) from None
                out.append(Run(len(out), {k: v for k, v in point.items() if k != "seed"}, seed, s))
        return out

    def _scenario_path(self, name: str | None = None) -> str | Path:
        """A scenario (default: the sweep's): a file beside the sweep file,
        else a name or path."""
        name = self.scenario if name is None else name
        if self.base is not None:
            for candidate in (self.base / name, self.base / f"{name}.toml"):
                if candidate.suffix == ".toml" and candidate.is_file():
                    return candidate
        return name

    def to_dict(self) -> dict[str, Any]:
        """The sweep as a sweep file's data."""
        return {
            "scenario": str(self._scenario_path()),
            "description": self.description,
            "seeds": self.seeds,
            "samples": self.samples,
            "draw_seed": self.draw_seed,
            "record": self.record,
            "plot": self.plot,
            "set": self.overrides,
            "grid": self.grid,
            "random": {k: list(v) for k, v in self.random.items()},
        }


def sweep(
    spec: Sweep | str | Path,
    *,
    grid: Mapping[str, Sequence[Any]] | None = None,
    random: Mapping[str, Sequence[Any]] | None = None,
    samples: int | None = None,
    seeds: int | None = None,
    draw_seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    record: str | None = None,
    plot: list[str] | None = None,
    out: str | Path | None = None,
    jobs: int | None = None,
    ray: bool | str = False,
    progress: bool = True,
) -> pd.DataFrame:
    """Run a sweep and return its table (a :class:`pandas.DataFrame`, one
    row per run in run order; see the module docs for the columns).

    `spec` is a :class:`Sweep`, a sweep file or shipped sweep name, or a
    scenario name or file; `grid` (key → values), `random` (key → ``(lo,
    hi)`` or ``(lo, hi, "log")``), `samples`, `seeds`, `draw_seed`,
    `overrides` (key → value, for every run), `record` and `plot` add to or
    replace what it says. Results go to `out` (default
    ``sweeps/NAME``); runs already finished there are not run again.

    `jobs` worker processes (default: the machine's cores; 1 runs in this
    process); with `ray` (True for a local Ray, or a cluster address such as
    ``"auto"`` or ``"ray://head:10001"``) the runs are Ray tasks instead, and
    `jobs` sets a local Ray's CPUs. A Ray cluster's nodes need this package
    installed; scenarios travel as data, so files need not be there.
    """
    import pandas as pd

    sw = spec if isinstance(spec, Sweep) else Sweep.load(spec)
    sw = sw.extend(grid, random, overrides, samples=samples, seeds=seeds, draw_seed=draw_seed, record=record, plot=plot)
    if jobs is not None and jobs < 1:
        raise ScenarioError(f"--jobs: expected at least 1, got {jobs}")
    runs = sw.runs()
    directory = Path(out) if out is not None else Path("sweeps") / sw.name
    (directory / "runs").mkdir(parents=True, exist_ok=True)
    outcomes = {r.id: o for r in runs if (o := _finished(directory, r)) is not None}
    todo = [r for r in runs if r.id not in outcomes]
    (directory / "sweep.json").write_text(json.dumps(sw.to_dict() | {"runs": len(runs)}, indent=2, default=str))

    bar = _bar(len(runs), len(outcomes), sw.name, progress)

    def done(outcome: Outcome) -> None:
        _keep(directory, outcome)
        outcomes[outcome.id] = outcome
        bar.update(1)
        if outcome.error or outcome.faults:
            bar.set_postfix_str(f"last: {'error' if outcome.error else 'fault'}", refresh=False)

    tasks = [Task(r.id, r.scenario, sw.record) for r in todo]
    try:
        run_tasks(tasks, done, jobs=jobs or default_jobs(), ray=ray)
    finally:  # also on Ctrl-C: the table and figure of what finished
        bar.close()
        rows = [_row(r, outcomes[r.id]) for r in runs if r.id in outcomes]
        table = pd.DataFrame(rows)
        _write(table, directory, sw)
    table.attrs["sweep"] = {"name": sw.name, "out": str(directory), "varied": sw.varied(), "runs": len(runs)}
    return table


def default_jobs() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def parse_grid(text: str) -> tuple[str, list[Any]]:
    """``--grid KEY=V1,V2,…`` (TOML values: ``0.5``, ``[1, 2]``, ``"x"``;
    bare words are strings) or ``KEY=LO:HI:N`` (N evenly spaced values),
    ``KEY=LO:HI:N:log`` (geometrically spaced)."""
    key, values = _pair(text, "--grid")
    parts = values.split(":")
    if len(parts) in (3, 4) and all(_is_number(p) for p in parts[:3]):
        lo, hi, n = float(parts[0]), float(parts[1]), parse_value(parts[2])
        scale = parts[3] if len(parts) == 4 else "linear"
        if not isinstance(n, int) or n < 1 or scale not in ("linear", "log") or (scale == "log" and min(lo, hi) <= 0):
            raise ScenarioError(f"--grid {text}: expected LO:HI:N or LO:HI:N:log (N ≥ 1, log needs LO, HI > 0)")
        space = np.geomspace(lo, hi, n) if scale == "log" else np.linspace(lo, hi, n)
        return key, [float(f"{v:.12g}") for v in space]
    try:
        parsed = tomllib.loads(f"v = [{values}]")["v"]
    except tomllib.TOMLDecodeError:
        parsed = [parse_value(v.strip()) for v in values.split(",")]
    if not parsed:
        raise ScenarioError(f"--grid {text}: no values")
    return key, parsed


def parse_random(text: str) -> tuple[str, tuple[float, float, str]]:
    """``--random KEY=LO:HI`` (uniform) or ``KEY=LO:HI:log``."""
    key, values = _pair(text, "--random")
    parts = values.split(":")
    if len(parts) not in (2, 3) or not all(_is_number(p) for p in parts[:2]):
        raise ScenarioError(f"--random {text}: expected KEY=LO:HI or KEY=LO:HI:log")
    return key, _draw_range(key, [parse_value(p) for p in parts])


def metric_names() -> list[str]:
    """The flattened metric columns every run has (``friction.GEOM`` and
    ``true_*`` as well, where a run has them)."""
    return list(_metric_columns())


def is_metric(name: str) -> bool:
    return name in _metric_columns() or name.startswith("friction.") or name in TIMING


# ------------------------------------------------------------------- helpers


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("asmc")
    except PackageNotFoundError:  # run from a source tree
        return "unknown"


def _find(name_or_path: str | Path) -> Path | None:
    """A sweep file: a shipped sweep's name, or a TOML file with a
    top-level `scenario` key (None for a scenario)."""
    p = Path(name_or_path)
    if p.suffix != ".toml" and not p.exists():
        shipped = SWEEPS / f"{name_or_path}.toml"
        return shipped if shipped.is_file() else None
    if not p.is_file():
        raise ScenarioError(f"{p}: no such file")
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{p}: not valid TOML: {e}") from None
    return p if "scenario" in data else None


def _mapping(data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, Mapping):
        raise ScenarioError(f"{key}: expected a table of KEY = VALUE, got {value!r}")
    return value


def _draw_range(key: str, spec: Any) -> tuple[float, float, str]:
    ok = isinstance(spec, list | tuple) and len(spec) in (2, 3)
    if ok:
        lo, hi, *rest = spec
        scale = rest[0] if rest else "linear"
        ok = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (lo, hi)) and lo <= hi
        ok = ok and scale in ("linear", "log") and (scale == "linear" or lo > 0)
        ok = ok and math.isfinite(lo) and math.isfinite(hi)
    if not ok:
        raise ScenarioError(f'--random {key}: expected [LO, HI] or [LO, HI, "log"] with LO ≤ HI, got {spec!r}')
    split_key(key)
    if isinstance(lo, int) and isinstance(hi, int) and scale == "linear":
        return (lo, hi, "integer")
    return (float(lo), float(hi), scale)


def _draw(rng: np.random.Generator, lo: float, hi: float, scale: str) -> float | int:
    if scale == "integer":
        return int(rng.integers(int(lo), int(hi) + 1))
    if scale == "log":
        return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))
    return float(rng.uniform(lo, hi))


def _pair(text: str, option: str) -> tuple[str, str]:
    key, sep, values = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"{option} {text!r}: expected KEY=VALUES")
    split_key(key.strip())
    return key.strip(), values.strip()


def _is_number(text: str) -> bool:
    value = parse_value(text)
    return isinstance(value, int | float) and not isinstance(value, bool)


def _show(value: Any) -> str:
    return json.dumps(value) if not isinstance(value, str) else value


def _finished(directory: Path, run: Run) -> Outcome | None:
    """A run's outcome from an earlier pass, unless it raised."""
    path = directory / "runs" / f"{run.id}.json"
    try:
        outcome = Outcome.from_dict(json.loads(path.read_text()))
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return None if outcome.error else outcome


def _keep(directory: Path, outcome: Outcome) -> None:
    """Write a finished run's outcome (and log) at once: a sweep that dies
    keeps it."""
    runs = directory / "runs"
    if outcome.mcap is not None:
        (runs / f"{outcome.id}.mcap").write_bytes(outcome.mcap)
    tmp = runs / f".{outcome.id}.json.tmp"
    tmp.write_text(json.dumps(outcome.to_dict(), indent=1))
    tmp.replace(runs / f"{outcome.id}.json")


def _cell(value: Any) -> Any:
    """A table cell: numbers, strings and bools as they are, the rest as JSON."""
    return value if isinstance(value, int | float | str | bool) else json.dumps(value)


def _flatten(metrics: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in metrics.items():
        if isinstance(value, Mapping):
            out |= _flatten(value, f"{prefix}{key}.")
        elif key != "faults":
            out[f"{prefix}{key}"] = _cell(value)
    return out


def _row(run: Run, outcome: Outcome) -> dict[str, Any]:
    return {
        "run": run.index,
        "id": run.id,
        **{k: _cell(v) for k, v in run.settings.items()},
        "seed": run.seed,
        "faulted": bool(outcome.faults),
        "fault": outcome.faults[0] if outcome.faults else "",
        "error": outcome.error,
        "task_time": outcome.task_time,
        **_flatten(outcome.metrics),
    }


def _write(table: pd.DataFrame, directory: Path, sw: Sweep) -> None:
    from asmc.sim.plots import sweep_figure

    table.to_csv(directory / "results.csv", index=False)
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        pass
    else:  # Parquet columns have one type: a swept key of mixed values ("none", 1.5) as text
        mixed = [c for c in table if table[c].dtype == object and len({type(v) for v in table[c]}) > 1]
        table.astype(dict.fromkeys(mixed, str)).to_parquet(directory / "results.parquet", index=False)
    if len(table):
        sweep_figure(table, sw.varied(), sw.plot, directory / "sweep.png", title=sw.name)


def _bar(total: int, already: int, label: str, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(
        total=total, initial=already, desc=label, unit="run", disable=None if enabled else True, dynamic_ncols=True
    )


def _metric_columns() -> dict[str, None]:
    """Every metric a run reports, flattened, from a run of two ticks."""
    global _COLUMNS
    if _COLUMNS is None:
        from asmc.sim.metrics import ROWS, WORK, Limits, Traces, metrics

        z6, z5 = np.zeros((2, 6)), np.zeros((2, len(ROWS)))
        work = np.zeros((2, len(WORK)))
        tr = Traces(np.array([0.0, 0.02]), z6, z6, z6, z5, z5, z5, z5.astype(bool), true_wrench=z6, work=work)
        m = metrics(tr, Limits(settle=0.0)) | {"wall_time": 0.0, "real_time_factor": 0.0}
        _COLUMNS = dict.fromkeys(_flatten(m))
    return _COLUMNS


_COLUMNS: dict[str, None] | None = None
