"""clusterflex: structural dynamics of clustered launch vehicles (a core with strap-on boosters), from Python.

The computations are the Rust library's (the same as the ``clusterflex`` command's, with the GIL
released); this layer turns their results into numpy arrays. Documentation: docs/python.md.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import os
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from . import _native

__all__ = [
    "ClusterflexError",
    "VehicleError",
    "AnalysisError",
    "Vehicle",
    "Modes",
    "LinearModel",
    "Simulation",
    "SweepResult",
    "sweep",
]

DEFAULT_N_MODES = 20
"""Elastic modes of the coupled model, as the commands' ``--modes`` default."""


class ClusterflexError(Exception):
    """Base class of the package's errors."""


class VehicleError(ClusterflexError, ValueError):
    """A refused input file: ``file``, and ``problems`` as ``(field path, message)`` pairs, all at once."""

    def __init__(self, message: str, file: str, problems: list[tuple[str, str]]):
        super().__init__(message)
        self.file = file
        self.problems = [tuple(p) for p in problems]

    @property
    def paths(self) -> list[str]:
        """The field paths of the problems, in file order."""
        return [path for path, _ in self.problems]


class AnalysisError(ClusterflexError, RuntimeError):
    """An analysis that failed (a numerical stage's typed error, with its cause), or a bad argument."""


def _call(function, *args):
    try:
        return function(*args)
    except _native.InputError as e:
        raise VehicleError(*e.args) from None
    except _native.AnalysisError as e:
        raise AnalysisError(*e.args) from None


def _columns(text: str) -> dict[str, np.ndarray]:
    """A CSV text as one array per column (floats where every cell is a number, else strings)."""
    reader = csv.reader(io.StringIO(text))
    header = next(reader)
    rows = list(reader)
    out = {}
    for j, name in enumerate(header):
        cells = [row[j] for row in rows]
        try:
            out[name] = np.array([float(c) if c != "" else np.nan for c in cells], dtype=float)
        except ValueError:
            out[name] = np.array(cells, dtype=object)
    return out


@dataclass
class Modes:
    """Free–free modes (liquid frozen), as ``clusterflex modes --json``.

    Arrays over the elastic modes: ``frequency_hz`` (Hz), ``angular_frequency`` (rad/s), ``modal_mass``
    (kg), ``character`` (str), ``energy_share`` (modes × bodies). ``shapes[body]`` holds ``station`` (m,
    along the body from its nose), ``displacement`` (modes × stations, m/√kg) and ``slope`` (rad/√kg).
    ``json`` is the CLI document itself.
    """

    frequency_hz: np.ndarray
    angular_frequency: np.ndarray
    modal_mass: np.ndarray
    character: list[str]
    bodies: list[str]
    energy_share: np.ndarray
    shapes: dict[str, dict[str, np.ndarray]]
    json: dict


@dataclass
class LinearModel:
    """ẋ = A x + B u, y = C x + D u with named signals and SI units (docs/linear-systems.md).

    ``control.ss(m.A, m.B, m.C, m.D)`` is the python-control system.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]
    inputs: list[str]
    outputs: list[str]
    state_units: list[str]
    input_units: list[str]
    output_units: list[str]
    json: dict


@dataclass
class Simulation:
    """A linear simulation of the file's scenario: ``time`` (s) and every channel (SI) by name."""

    time: np.ndarray
    channels: dict[str, np.ndarray]
    summary: dict


@dataclass
class SweepResult:
    """A sweep's table (``columns``: one array per column of ``cases.csv``), its CSV text, statistics and
    figures (file name → SVG text)."""

    columns: dict[str, np.ndarray]
    csv: str
    statistics: dict
    figures: dict[str, str] = field(default_factory=dict)

    def to_pandas(self):
        """The table as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.read_csv(io.StringIO(self.csv))


class Vehicle:
    """A validated vehicle description: the file as written (a dict) and the name used in messages."""

    def __init__(self, document: dict, file: str = "<dict>"):
        self._json = json.dumps(document)
        self.file = file
        _call(_native.check, self._json, file)
        self._document = copy.deepcopy(document)

    @classmethod
    def from_file(cls, path: str | os.PathLike) -> "Vehicle":
        """Read and validate a vehicle file (TOML, or JSON for a ``.json`` name)."""
        path = os.fspath(path)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        document = json.loads(_call(_native.parse, text, path))
        return cls(document, path)

    @classmethod
    def from_dict(cls, document: dict, file: str = "<dict>") -> "Vehicle":
        """Validate a vehicle description given as a dict with the file's fields."""
        return cls(document, file)

    def to_dict(self) -> dict:
        """The description as a dict with the file's fields (a copy)."""
        return copy.deepcopy(self._document)

    @property
    def name(self) -> str:
        return self._document["name"]

    def check(self) -> dict:
        """Mass (kg), CG (core station, m), pitch inertia (kg m²) and counts."""
        return json.loads(_call(_native.check, self._json, self.file))

    def modes(self, model: str = "multi", connection: Optional[str] = None, n: int = 10,
              **structure: Any) -> Modes:
        """Free–free modes: ``model`` "multi", "single" or "core-only", ``connection`` None (as in the
        file), "rigid" or "elastic", ``n`` elastic modes; ``kinematics``, ``formulation``, ``core_modes``,
        ``booster_modes`` as the structural flags (docs/python.md)."""
        text, shapes_csv = _call(_native.modes, self._json, self.file, _structure(model, connection, **structure),
                                 n)
        doc = json.loads(text)
        elastic = [m for m in doc["modes"] if m["kind"] == "elastic"]
        bodies = list(elastic[0]["energy_share"]) if elastic else []
        return Modes(
            frequency_hz=np.array([m["frequency_hz"] for m in elastic]),
            angular_frequency=np.array([m["angular_frequency"] for m in elastic]),
            modal_mass=np.array([m["modal_mass"] for m in elastic]),
            character=[m["character"] for m in elastic],
            bodies=bodies,
            energy_share=np.array([[m["energy_share"][b] for b in bodies] for m in elastic]),
            shapes=_shapes(shapes_csv, len(elastic)),
            json=doc,
        )

    def slosh(self, n: Optional[int] = None) -> dict:
        """Each tank's spring–mass slosh modes (the ``slosh --json`` document)."""
        return json.loads(_call(_native.slosh, self._json, self.file, n))

    def _variant(self, model, connection, slosh, n_modes, structure):
        return (self._json, self.file, _structure(model, connection, **structure), slosh, n_modes)

    def linearize(self, model: str = "multi", connection: Optional[str] = None, slosh: bool = True,
                  n_modes: int = DEFAULT_N_MODES, control: str = "pd", **structure: Any) -> LinearModel:
        """The linear model of the time slice (``clusterflex linearize``)."""
        doc = json.loads(_call(_native.linearize, *self._variant(model, connection, slosh, n_modes, structure), control))
        n, m, p = doc["n_states"], doc["n_inputs"], doc["n_outputs"]
        return LinearModel(
            A=np.array(doc["a"], dtype=float).reshape(n, n),
            B=np.array(doc["b"], dtype=float).reshape(n, m),
            C=np.array(doc["c"], dtype=float).reshape(p, n),
            D=np.array(doc["d"], dtype=float).reshape(p, m),
            states=doc["state_names"],
            inputs=doc["input_names"],
            outputs=doc["output_names"],
            state_units=doc["state_units"],
            input_units=doc["input_units"],
            output_units=doc["output_units"],
            json=doc,
        )

    def poles(self, model: str = "multi", connection: Optional[str] = None, slosh: bool = True,
              n_modes: int = DEFAULT_N_MODES, control: str = "pd", **structure: Any) -> dict:
        """Open- and closed-loop poles (the ``poles --json`` document) with ``open_loop`` and
        ``closed_loop`` also as complex arrays under ``"open_loop_array"``/``"closed_loop_array"``."""
        doc = json.loads(_call(_native.poles, *self._variant(model, connection, slosh, n_modes, structure), control))
        for key in ("open_loop", "closed_loop"):
            if doc[key] is not None:
                doc[key + "_array"] = np.array([p["re"] + 1j * p["im"] for p in doc[key]])
        return doc

    def margins(self, model: str = "multi", connection: Optional[str] = None, slosh: bool = True,
                n_modes: int = DEFAULT_N_MODES, points: int = 1000, **structure: Any) -> dict:
        """Attitude-loop margins with flex and slosh (the ``margins --json`` document)."""
        return json.loads(_call(_native.margins, *self._variant(model, connection, slosh, n_modes, structure), points))

    def simulate(self, model: str = "multi", connection: Optional[str] = None, slosh: bool = True,
                 n_modes: int = DEFAULT_N_MODES, control: str = "pd",
                 duration: Optional[float] = None, **structure: Any) -> Simulation:
        """The linear model's exact response to the file's scenario: time and every channel."""
        summary, text = _call(_native.simulate, *self._variant(model, connection, slosh, n_modes, structure), control,
                              duration)
        columns = _columns(text)
        time_key = next(iter(columns))
        return Simulation(time=columns.pop(time_key), channels=columns, summary=json.loads(summary))

    def study(self, out: str | os.PathLike, force: bool = False) -> str:
        """The paper's whole study into directory ``out`` (report.html …); returns the run summary."""
        return _call(_native.study, self._json, self.file, os.fspath(out), force)


def _structure(model: str, connection: Optional[str], kinematics: Optional[str] = None,
               formulation: Optional[str] = None, core_modes: Optional[int] = None,
               booster_modes: Optional[int] = None) -> tuple:
    """The structural flags of every command that takes ``--connection``, in the compiled module's order:
    ``model`` "multi" | "single" | "core-only", ``connection`` None | "rigid" | "elastic", ``kinematics``
    None | "pin" | "chord", ``formulation`` None | "finite-element" | "component-modes", ``core_modes`` and
    ``booster_modes`` (component modes only); None is "as in the file". A bad value raises ValueError."""
    return (model, connection, kinematics, formulation, core_modes, booster_modes)


def _shapes(text: str, n_modes: int) -> dict[str, dict[str, np.ndarray]]:
    reader = csv.reader(io.StringIO(text))
    next(reader)
    by_body: dict[str, dict[int, list]] = {}
    for body, station, mode, w, slope in reader:
        by_body.setdefault(body, {}).setdefault(int(mode), []).append((float(station), float(w), float(slope)))
    out = {}
    for body, modes in by_body.items():
        first = np.array(modes[1])
        out[body] = {
            "station": first[:, 0],
            "displacement": np.array([[p[1] for p in modes[k]] for k in range(1, n_modes + 1)]),
            "slope": np.array([[p[2] for p in modes[k]] for k in range(1, n_modes + 1)]),
        }
    return out


def _sweep_text(sweep) -> tuple[str, str]:
    """A sweep description as (TOML text, name): a path, or the text itself."""
    if isinstance(sweep, os.PathLike) or (isinstance(sweep, str) and "\n" not in sweep and os.path.exists(sweep)):
        path = os.fspath(sweep)
        with open(path, encoding="utf-8") as f:
            return f.read(), path
    return sweep, "<sweep>"


def _run_chunks(document_json: str, file: str, sweep_text: str, sweep_file: str, chunks: list[int]) -> str:
    """One Dask task: the rows of ``chunks`` as CSV text."""
    from clusterflex import _native as native

    return native.sweep_run(document_json, file, sweep_text, sweep_file, chunks)


def sweep(vehicle: Vehicle, sweep, client=None, chunks_per_task: int = 1) -> SweepResult:
    """Run a dispersion sweep (docs/sweeps.md): locally on all cores, or over a Dask cluster.

    ``sweep`` is a path to the sweep description or its TOML text. With ``client`` (a
    ``dask.distributed.Client``) the chunks run as tasks on its workers (each task ``chunks_per_task``
    chunks) and are gathered into the same table, bit for bit, as the local run's.
    """
    text, name = _sweep_text(sweep)
    args = (vehicle._json, vehicle.file, text, name)
    n_chunks = _call(_native.sweep_chunks, *args)
    if client is None:
        parts = [_call(_native.sweep_run, *args, list(range(n_chunks)))]
    else:
        groups = [list(range(s, min(s + chunks_per_task, n_chunks))) for s in range(0, n_chunks, chunks_per_task)]
        futures = client.map(_run_chunks, *[[a] * len(groups) for a in args], groups, pure=False)
        parts = client.gather(futures)
    files = dict(_call(_native.sweep_gather, *args, parts))
    table = files.pop("cases.csv")
    statistics = json.loads(files.pop("statistics.json"))
    files.pop("statistics.csv")
    return SweepResult(columns=_columns(table), csv=table, statistics=statistics, figures=files)
