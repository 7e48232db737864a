"""ambrotor: flexible rotors on active magnetic bearings (FE model, modes, Campbell diagram,
EROM, AMB plant, PID + LQ control design), from Python.

>>> import ambrotor as ab
>>> rotor = ab.Rotor.from_file("examples/seed_rotor.toml")
>>> camp = rotor.campbell(np.linspace(0, 400, 101))
>>> camp.frequency_hz.shape           # (branches, speeds)

Units are SI, frequencies and speeds in Hz. Every result has numpy arrays, the names of their
rows/columns, and ``to_dict()``. A :class:`Rotor` is one study of the library: each result is
computed once per set of inputs and kept (a second ``design()`` over the same speeds costs
nothing, :meth:`Rotor.computations` counts).

Errors are subclasses of :class:`AmbrotorError`, each with the library's message (the CLI's
text) and ``variant``, the name of the library's error: :class:`InputError` (a request refused:
speeds that do not increase, an unknown name, a model too large for what was asked) and its
subclass :class:`RotorFileError` (a bad rotor file, with ``file``, ``line``, ``column``, ``key``
and ``reason``); :class:`DesignError` (a controller that cannot be designed, a rotor that
cannot stand); :class:`SimulationError`; :class:`NumericsError` (a numerical kernel failed).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import (AmbrotorError, DesignError, InputError, NumericsError, RotorFileError,
                      SimulationError)

__all__ = [
    "AmbrotorError", "InputError", "RotorFileError", "DesignError", "SimulationError",
    "NumericsError", "Rotor", "RunUp", "RunUpRun", "Info", "Mode", "Modes", "Branch",
    "CriticalSpeed", "Campbell", "Erom", "StateSpace", "Frf", "Design",
]
__version__ = "0.1.0"


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if hasattr(v, "to_dict"):
        return v.to_dict()
    return v


class _Result:
    """Base of the result objects: ``to_dict()`` gives plain Python types (lists, not arrays)."""

    def to_dict(self) -> Dict[str, Any]:
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)}  # type: ignore[arg-type]


@dataclass
class Info(_Result):
    """Mass properties and description of a rotor (SI units)."""
    name: str
    length_m: float
    mass_kg: float
    cg_z_m: float
    diametral_inertia_cg_kg_m2: float
    polar_inertia_kg_m2: float
    nodes_z_m: np.ndarray
    elements: int
    dof: int
    sections: List[dict]
    materials: List[dict]
    disks: List[dict]
    bearings: List[dict]
    ambs: List[dict]
    sensors: List[dict]
    options: dict

    def stations(self) -> Dict[str, float]:
        """Named stations (disks, bearings, AMBs, sensors) and their z, m."""
        out: Dict[str, float] = {}
        for group in (self.disks, self.bearings, self.ambs, self.sensors):
            for s in group:
                out[s["name"]] = s["z"]
        return out


@dataclass
class Mode(_Result):
    """One mode at a speed: damped frequency (Hz), damping ratio, whirl, shape at the nodes."""
    frequency_hz: float
    damping_ratio: float
    eigenvalue: complex
    whirl: str
    whirl_ratio: float
    rigid: bool
    modal_mass: float
    x: np.ndarray
    y: np.ndarray


@dataclass
class Modes(_Result):
    """The modes at one speed, lowest first; ``frequency_hz`` etc. are arrays over the modes."""
    speed_hz: float
    modes: List[Mode]
    rigid_body: List[dict]
    basis_size: int
    isotropic: bool
    nodes_z_m: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.array([m.frequency_hz for m in self.modes])

    @property
    def damping_ratio(self) -> np.ndarray:
        return np.array([m.damping_ratio for m in self.modes])

    @property
    def whirl(self) -> List[str]:
        return [m.whirl for m in self.modes]

    def plot(self, ax=None):
        """The mode shapes along the rotor (matplotlib, :func:`ambrotor.plot.modes`)."""
        from . import plot
        return plot.modes(self, ax)


@dataclass
class Branch(_Result):
    label: str
    whirl: str
    rigid: bool
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray


@dataclass
class CriticalSpeed(_Result):
    speed_hz: float
    branch: str
    whirl: str
    rigid: bool
    damping_ratio: float


@dataclass
class Campbell(_Result):
    """Campbell diagram: ``frequency_hz[b, s]`` of branch ``branches[b]`` at ``speeds_hz[s]``
    (NaN where a branch does not exist), and the critical speeds (crossings of the 1x line)."""
    speeds_hz: np.ndarray
    branch_labels: List[str]
    whirl: List[str]
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    branches: List[Branch]
    critical_speeds: List[CriticalSpeed]
    basis_size: int

    @property
    def critical_speeds_hz(self) -> np.ndarray:
        return np.array([c.speed_hz for c in self.critical_speeds])

    def plot(self, ax=None):
        """The diagram, 1x line and critical speeds (matplotlib, :func:`ambrotor.plot.campbell`)."""
        from . import plot
        return plot.campbell(self, ax)


@dataclass
class Erom(_Result):
    """The EROM: rigid elements, modal frequencies/masses and the element spring matrix.

    ``modal_frequency_hz``: the retained free-free FE modes; ``erom_frequency_hz``: the
    undamped linear EROM's, mode by mode (like for like)."""
    rotor: str
    element_names: List[str]
    elements: List[dict]
    reference_body: dict
    modal_frequency_hz: np.ndarray
    erom_frequency_hz: np.ndarray
    modal_mass_kg: np.ndarray
    springs_n_per_m: np.ndarray
    residual: float
    residuals: List[Tuple[str, float]]
    warnings: List[str]
    damping_ratio: float


@dataclass
class StateSpace(_Result):
    """``x' = A x + B u``, ``y = C x + D u`` with the names of states, inputs and outputs."""
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    states: List[str]
    inputs: List[str]
    outputs: List[str]
    speed_hz: float
    amb: bool

    @property
    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.a)

    def to_control(self):
        """The system as a ``control.StateSpace`` (python-control), with the signal names."""
        try:
            import control
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("StateSpace.to_control() needs python-control: pip install control") from e
        return control.ss(self.a, self.b, self.c, self.d, states=list(self.states),
                          inputs=list(self.inputs), outputs=list(self.outputs))


@dataclass
class Frf(_Result):
    """Receptance ``H(f)`` (m/N, complex) of the full FE model between two stations."""
    frequency_hz: np.ndarray
    h: np.ndarray
    input: str
    output: str
    speed_hz: float

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.h)

    @property
    def phase_deg(self) -> np.ndarray:
        return np.degrees(np.unwrap(np.angle(self.h)))

    def plot(self, ax=None):
        """Magnitude and phase (matplotlib, :func:`ambrotor.plot.frf`); ``ax`` a pair of axes."""
        from . import plot
        return plot.frf(self, ax)


@dataclass
class Design(_Result):
    """PID levitation + LQ vibration control design (see ``ambrotor design``); ``summary`` is
    the document ``ambrotor design --json`` prints (verdicts, margins, critical speeds)."""
    gains: np.ndarray
    gains_tuned: bool
    #: The speeds the LQ is designed for (1x crossings of the FE rotor's own Campbell diagram),
    #: not the machine's critical speeds (``summary["closed_loop_critical_speeds_hz"]``).
    lq_target_speeds_hz: np.ndarray
    rigid_modes_hz: np.ndarray
    speeds_hz: np.ndarray
    stable_pid: np.ndarray
    stable_lq: np.ndarray
    stable_lqg: np.ndarray
    max_real_pid: np.ndarray
    max_real_lq: np.ndarray
    reductions: List[dict]
    sensitivity_pid: np.ndarray
    sensitivity_lq: np.ndarray
    weight_met: bool
    summary: dict = field(repr=False)
    raw: dict = field(repr=False)

    def plot(self, ax=None):
        """Closed-loop stability over the speeds (matplotlib, :func:`ambrotor.plot.design`)."""
        from . import plot
        return plot.design(self, ax)


@dataclass
class RunUpRun(_Result):
    """One controller's run-up on the nonlinear rotor and AMBs (``ambrotor simulate runup``):
    its verdict in words, the largest displacement at each sensor (m) and current of each AMB
    (A), the touchdowns and the unbalance-response peaks; ``summary`` is the whole record."""
    controller: str
    verdict: str
    touchdown: bool
    current_saturated: bool
    max_displacement_m: np.ndarray
    max_current_a: np.ndarray
    passed_critical_speeds_hz: np.ndarray
    ran_away_at_hz: Optional[float]
    peaks: List[dict]
    touchdowns: List[dict]
    summary: dict = field(repr=False)


@dataclass
class RunUp(_Result):
    """The run-up of each controller asked for, at the loop as built's sample rate; ``note``
    says which unbalance was used when the file gives none."""
    sample_rate_hz: float
    duration_s: float
    steps: int
    #: The design's LQ targets; each run's critical speeds are in its ``summary``.
    lq_target_speeds_hz: np.ndarray
    runs: Dict[str, RunUpRun]
    note: Optional[str]


def _complex(parts: Tuple[List[float], List[float]]) -> np.ndarray:
    """A complex array from the (real parts, imaginary parts) the extension returns."""
    re, im = parts
    return np.array(re, dtype=float) + 1j * np.array(im, dtype=float)


def _speeds(speeds_hz) -> List[float]:
    s = np.asarray(speeds_hz, dtype=float).ravel()
    return s.tolist()


class Rotor:
    """A rotor: its validated description and FE model. Make one with :meth:`from_file`,
    :meth:`from_toml` or :meth:`from_ross`."""

    def __init__(self, native: "_native.NativeRotor"):
        self._native = native

    @classmethod
    def from_file(cls, path) -> "Rotor":
        """Read an ambrotor rotor file (TOML). Raises :class:`RotorFileError`."""
        return cls(_native.from_file(str(path)))

    @classmethod
    def from_toml(cls, text: str, name: str = "<string>") -> "Rotor":
        """Parse rotor-file text; ``name`` is the file name used in error messages."""
        return cls(_native.from_toml(text, name))

    @classmethod
    def from_ross(cls, path) -> "Rotor":
        """Read a rotor saved by ROSS 3.x (``rotor.save("file.toml")``): shaft elements
        (tapered too), disks, constant linear bearings; anything else raises
        :class:`RotorFileError` naming it."""
        return cls(_native.from_ross(str(path)))

    def to_toml(self) -> str:
        """Rotor-file text of the mechanical rotor (materials, shaft, disks, bearings)."""
        return self._native.to_toml()

    def info(self) -> Info:
        """Mass, centre of gravity, inertias, mesh and stations."""
        d = self._native.info()
        d["nodes_z_m"] = np.array(d["nodes_z_m"])
        return Info(**d)

    def modes(self, speed_hz: float = 0.0, count: int = 6) -> Modes:
        """The ``count`` lowest modes at spin ``speed_hz`` (Hz)."""
        d = self._native.modes(float(speed_hz), int(count))
        modes = []
        for m in d["modes"]:
            m["eigenvalue"] = complex(*m["eigenvalue"])
            m["x"] = _complex(m["x"])
            m["y"] = _complex(m["y"])
            modes.append(Mode(**m))
        d["modes"] = modes
        d["nodes_z_m"] = np.array(d["nodes_z_m"])
        return Modes(**d)

    def campbell(self, speeds_hz: Sequence[float], count: int = 6) -> Campbell:
        """Campbell diagram over increasing ``speeds_hz``: ``count`` branches per whirl."""
        d = self._native.campbell(_speeds(speeds_hz), int(count))
        nan = float("nan")
        branches = [
            Branch(label=b["label"], whirl=b["whirl"], rigid=b["rigid"],
                   frequency_hz=np.array([nan if v is None else v for v in b["frequency_hz"]]),
                   damping_ratio=np.array([nan if v is None else v for v in b["damping_ratio"]]))
            for b in d["branches"]
        ]
        n = len(d["speeds_hz"])
        return Campbell(
            speeds_hz=np.array(d["speeds_hz"]),
            branch_labels=[b.label for b in branches],
            whirl=[b.whirl for b in branches],
            frequency_hz=np.array([b.frequency_hz for b in branches]).reshape(len(branches), n),
            damping_ratio=np.array([b.damping_ratio for b in branches]).reshape(len(branches), n),
            branches=branches,
            critical_speeds=[CriticalSpeed(**c) for c in d["critical_speeds"]],
            basis_size=d["basis_size"],
        )

    def erom(self) -> Erom:
        """The Extended Reduced Order physical Model (rigid elements and springs)."""
        d = self._native.erom()
        return Erom(
            rotor=d["rotor"], element_names=[e["name"] for e in d["elements"]],
            elements=d["elements"], reference_body=d["reference_body"],
            modal_frequency_hz=np.array(d["frequencies_hz"]["fe"]),
            erom_frequency_hz=np.array(d["frequencies_hz"]["erom"]),
            modal_mass_kg=np.array(d["modal_mass_kg"]),
            springs_n_per_m=np.array(d["spring_matrix_n_per_m"]), residual=d["residual"],
            residuals=[(r["constraint"], r["relative_residual"]) for r in d["residuals"]],
            warnings=d["warnings"], damping_ratio=d["frequencies_hz"]["damping_ratio"],
        )

    def statespace(self, speed_hz: float = 0.0, amb: bool = True) -> StateSpace:
        """The linear radial model at ``speed_hz``: with ``amb`` the AMB plant (coil currents
        in, sensor displacements out), else the free mechanical rotor (forces in)."""
        d = self._native.statespace(float(speed_hz), bool(amb))
        nx = len(d["states"])
        nu, ny = len(d["inputs"]), len(d["outputs"])
        shape = {"a": (nx, nx), "b": (nx, nu), "c": (ny, nx), "d": (ny, nu)}
        for k, s in shape.items():
            d[k] = np.array(d[k], dtype=float).reshape(s)
        return StateSpace(**d)

    def _station(self, where: Union[str, Tuple[float, str]]) -> Tuple[float, str, str]:
        if isinstance(where, str):
            name, sep, direction = where.rpartition("_")
            stations = self.info().stations()
            if not sep or name not in stations:
                raise InputError(f"\"{where}\": expected STATION_x or STATION_y with a station of "
                                    f"{sorted(stations)}")
            return stations[name], direction, where
        z, direction = where
        return float(z), direction, f"z={z}_{direction}"

    def frf(self, input: Union[str, Tuple[float, str]], output: Union[str, Tuple[float, str]],
            frequencies_hz: Sequence[float], speed_hz: float = 0.0) -> Frf:
        """Receptance of the full FE model from a force at ``input`` to the displacement at
        ``output``: each ``"STATION_x"``/``"STATION_y"`` or ``(z, "x"|"y")``."""
        zi, di, ni = self._station(input)
        zo, do, no = self._station(output)
        freqs = _speeds(frequencies_hz)
        h = _complex(self._native.frf((zi, di), (zo, do), freqs, float(speed_hz)))
        return Frf(frequency_hz=np.array(freqs), h=h, input=ni, output=no,
                   speed_hz=float(speed_hz))

    def design(self, speeds_hz: Optional[Sequence[float]] = None) -> Design:
        """PID levitation and LQ vibration control over ``speeds_hz`` (default 0-400 Hz, 41)."""
        speeds = _speeds(np.linspace(0.0, 400.0, 41) if speeds_hz is None else speeds_hz)
        d = self._native.design(speeds)
        return Design(
            gains=np.array(d["gains"]), gains_tuned=d["gains_tuned"],
            lq_target_speeds_hz=np.array(d["lq_target_speeds_hz"]),
            rigid_modes_hz=np.array(d["rigid_modes_hz"]), speeds_hz=np.array(d["pid"]["speeds_hz"]),
            stable_pid=np.array(d["pid"]["stable"]), stable_lq=np.array(d["lq"]["stable"]),
            stable_lqg=np.array(d["lqg"]["stable"]), max_real_pid=np.array(d["pid"]["max_real"]),
            max_real_lq=np.array(d["lq"]["max_real"]), reductions=d["reductions"],
            sensitivity_pid=np.array(d["sensitivity_pid"]),
            sensitivity_lq=np.array(d["sensitivity_lq"]), weight_met=d["weight_met"],
            summary=d["summary"], raw=d,
        )

    def computations(self) -> Dict[str, int]:
        """How many times this rotor's study computed each stage (``fe_model``, ``modes``,
        ``campbell``, ``erom``, ``design``: each distinct set of inputs once), and this
        process's Campbell diagrams and designs by every caller (``process_campbell``,
        ``process_design``)."""
        return dict(self._native.computations())

    def simulate(
        self,
        scenario: str,
        controller: str = "all",
        speed_hz: Optional[float] = None,
        sample_rate_hz: Optional[float] = None,
    ) -> dict:
        """Time simulation on the nonlinear rotor and AMBs under the digital controller.

        ``sample_rate_hz``: None for the loop as built (the file's ``[controller.chain]`` rate,
        else the default 10 kHz), as ``ambrotor simulate`` runs it.

        ``scenario``: ``"levitation"``, ``"unbalance"`` (needs ``speed_hz``) or ``"runup"``;
        ``controller``: ``"pid"``, ``"lq"``, ``"lqg"`` or ``"all"``. Returns the dictionary of
        ``ambrotor simulate --json``: one summary per controller (``touchdown``, ``touchdowns``,
        ``max_displacement_m``, ``max_current_a``, ``current_saturated``, ``peaks``,
        ``passed_critical_speeds_hz``, ...), and ``sample_rate_hz``, ``duration_s``, ``steps``;
        ``note`` when the file has no ``[[unbalance]]`` and the run took the CLI's default
        (ISO 21940-11 G 2.5 at the heaviest disk; not for levitation).
        """
        kinds = ["pid", "lq", "lqg"] if controller == "all" else [controller]
        rate = None if sample_rate_hz is None else float(sample_rate_hz)
        return self._native.simulate(scenario, kinds, speed_hz, rate)

    def runup(self, controller: str = "all", sample_rate_hz: Optional[float] = None) -> RunUp:
        """The run-up through the critical speeds (the file's ``[runup]``) under ``controller``
        (``"pid"``, ``"lq"``, ``"lqg"`` or ``"all"``), as a :class:`RunUp`."""
        d = self.simulate("runup", controller=controller, sample_rate_hz=sample_rate_hz)
        kinds = ["pid", "lq", "lqg"] if controller == "all" else [controller]
        runs = {
            k: RunUpRun(
                controller=k, verdict=s["verdict"], touchdown=s["touchdown"],
                current_saturated=s["current_saturated"],
                max_displacement_m=np.array(s["max_displacement_m"], dtype=float),
                max_current_a=np.array(s["max_current_a"], dtype=float),
                passed_critical_speeds_hz=np.array(s["passed_critical_speeds_hz"], dtype=float),
                ran_away_at_hz=s["ran_away_at_hz"], peaks=s["peaks"], touchdowns=s["touchdowns"],
                summary=s,
            )
            for k, s in ((k, d[k]) for k in kinds)
        }
        return RunUp(sample_rate_hz=d["sample_rate_hz"], duration_s=d["duration_s"],
                     steps=d["steps"], lq_target_speeds_hz=np.array(d["lq_target_speeds_hz"]),
                     runs=runs, note=d.get("note"))

    def __repr__(self) -> str:
        i = self.info()
        return f"<ambrotor.Rotor {i.name!r}: {i.length_m:.4g} m, {i.mass_kg:.4g} kg, {i.elements} elements>"
