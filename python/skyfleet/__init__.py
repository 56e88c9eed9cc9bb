"""skyfleet from Python: the same Rust engine as the ``skyfleet`` command line.

- :func:`trim` and :func:`linearize`: an aircraft's equilibrium and its linear model, as
  ``skyfleet trim --json`` and ``skyfleet linearize --json`` print them.
- :func:`atmosphere`: the ISA and airspeed table of ``skyfleet atmosphere`` as numpy columns.
- :class:`Fleet`: a scene's fleet, stepped from Python with the GIL released; states and
  controls as numpy arrays, so a controller or a learning agent can close the loop.
- :func:`montecarlo`: a Monte Carlo study; its outcomes as a pandas DataFrame (or a dict of
  numpy arrays without pandas) and its summary as a dict.

Every error is a :class:`SkyfleetError` carrying the command line's one-line message.
See ``docs/python.md``.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Union

import numpy as np

if TYPE_CHECKING:
    from typing_extensions import TypedDict, Unpack

    class Condition(TypedDict, total=False):
        """The keywords of :func:`trim` and :func:`linearize` after the altitude."""

        mach: float
        tas_mps: float
        cas_mps: float
        eas_mps: float
        bank_deg: float
        turn_rate_degps: float
        flight_path_deg: float
        flap_deg: float
        geopotential: bool

from . import _skyfleet
from ._skyfleet import CONTROL_NAMES, STATE_NAMES, Fleet, SkyfleetError, __version__

__all__ = [
    "CONTROL_NAMES",
    "STATE_NAMES",
    "Fleet",
    "SkyfleetError",
    "StudyResult",
    "atmosphere",
    "linearize",
    "montecarlo",
    "trim",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]


def trim(aircraft: PathLike, altitude_m: float, **condition: Unpack[Condition]) -> Dict[str, Any]:
    """The equilibrium of an aircraft at an altitude and one speed.

    ``aircraft`` is a TOML file or the name of a built-in aircraft (``"transport"``,
    ``"bizjet"``).

    Keywords (the stubs list them): exactly one of ``mach``, ``tas_mps``, ``cas_mps``,
    ``eas_mps``; a coordinated turn by ``bank_deg`` (> 0 right) or ``turn_rate_degps``;
    ``flight_path_deg`` (> 0 climbs, default 0), ``flap_deg`` (0), ``geopotential`` (read
    ``altitude_m`` as geopotential, False). Returns the dict of ``skyfleet trim --json``: SI
    scalars (``alpha_rad``, ``tail_rad``, ``engine_speed``, ``thrust_n`` …), ``iterations``, and
    ``state`` / ``controls`` by name.
    """
    return _skyfleet.solve_condition("trim", os.fspath(aircraft), float(altitude_m), **condition)


def linearize(aircraft: PathLike, altitude_m: float, **condition: Unpack[Condition]) -> Dict[str, Any]:
    """The linear model of eqs 1.82–1.83 about the trim :func:`trim` finds (same keywords).

    Returns a dict: ``trim`` (as :func:`trim`), the names ``states``, ``inputs``,
    ``interface``, ``outputs``; ``matrices`` {name: float64 array} for ``A_prime``,
    ``B_prime``, ``A_lon``, ``B_lon``, ``A_lat``, ``B_lat``, ``A``, ``B``, ``C``, ``D``,
    ``E``, ``F``; ``labels`` {name: {"rows": [...], "columns": [...]}}; ``eigenvalues``
    {"longitudinal" | "lateral" | "full": complex array}; ``modes`` {system: [dict]} with
    ``name`` (e.g. "short_period", "phugoid", "dutch_roll"), ``eigenvalue`` (complex),
    damping, period, time constants and ``eigenvector`` {state: complex}.
    """
    raw = _skyfleet.solve_condition("linearize", os.fspath(aircraft), float(altitude_m), **condition)
    matrices = raw.pop("matrices")
    raw["matrices"] = {name: np.array(m["values"], dtype=np.float64) for name, m in matrices.items()}
    raw["labels"] = {name: {"rows": m["rows"], "columns": m["columns"]} for name, m in matrices.items()}
    raw["eigenvalues"] = {
        system: np.array([complex(re, im) for re, im in pairs], dtype=np.complex128)
        for system, pairs in raw["eigenvalues"].items()
    }
    for modes in raw["modes"].values():
        for mode in modes:
            mode["eigenvalue"] = complex(*mode["eigenvalue"])
            mode["eigenvector"] = {state: complex(re, im) for state, (re, im) in mode["eigenvector"].items()}
    return raw


def atmosphere(
    altitudes_m: Union[float, Sequence[float], np.ndarray],
    mach: Union[None, float, Sequence[float], np.ndarray] = None,
    *,
    geopotential: bool = False,
    tropopause: str = "printed",
) -> Dict[str, np.ndarray]:
    """The ISA atmosphere (and airspeeds) at altitudes, as ``skyfleet atmosphere``.

    Returns {column: float64 array} with the CLI's column names (``h_m``, ``H_m``, ``T_K``,
    ``P_Pa``, ``rho_kgm3``, ``a_mps``, ``delta``, ``theta``, ``sigma``, ``g_invsq_mps2``,
    and with ``mach`` also ``mach``, ``tas_mps``, ``eas_mps``, ``cas_mps``, ``qbar_Pa``,
    ``qc_Pa``, ``p_stag_Pa``, ``T_stag_K``): one row per altitude, or per altitude and Mach
    number (Mach varying fastest), as the CLI's rows. ``tropopause`` is "printed" or "derived".
    """
    altitudes = np.atleast_1d(np.asarray(altitudes_m, dtype=np.float64)).ravel().tolist()
    machs = None if mach is None else np.atleast_1d(np.asarray(mach, dtype=np.float64)).ravel().tolist()
    return _skyfleet.atmosphere(altitudes, machs, geopotential, tropopause)


class StudyResult:
    """A Monte Carlo study's results.

    - ``outcomes``: one row per sample, columns ``sample``, ``status``, the dispersed inputs
      and the outcomes, as in ``outcomes.csv``: a pandas DataFrame when pandas is importable,
      else a dict of numpy arrays.
    - ``summary``: ``summary.json`` as a dict (statuses, statistics of inputs and outcomes).
    - ``columns``: the input and outcome names; ``values``: their (samples × columns) array.
    """

    def __init__(self, raw: Dict[str, Any], out: Optional[str]) -> None:
        self.columns: List[str] = list(raw["columns"])
        self.values: np.ndarray = raw["values"]
        self.summary: Dict[str, Any] = raw["summary"]
        self.out = out
        table: Dict[str, Any] = {"sample": raw["sample"], "status": np.array(raw["status"], dtype=object)}
        for index, name in enumerate(self.columns):
            table[name] = self.values[:, index]
        try:
            import pandas
        except ImportError:
            self.outcomes: Any = table
        else:
            self.outcomes = pandas.DataFrame(table)

    def __repr__(self) -> str:
        return f"StudyResult({len(self.values)} samples, columns {self.columns})"


def montecarlo(
    scene: PathLike,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    threads: int = 1,
    out: Optional[PathLike] = None,
    *,
    plots: bool = True,
    record: bool = True,
    sampling: Optional[str] = None,
) -> StudyResult:
    """Flies the Monte Carlo study of a scene (its ``[monte_carlo]`` section), as
    ``skyfleet montecarlo``: ``samples`` and ``seed`` replace the scene's; the GIL is released
    while it flies. With ``out``, writes the CLI's files into that folder (outcomes.csv,
    summary.json, fan.json, plots/ unless ``plots=False``, watch.mcap unless ``record=False``).
    ``sampling`` replaces the scene's sampling plan ("random", "sobol", "latin_hypercube"), as
    ``--sampling``; ``summary["requirements"]`` holds the verdicts of the scene's requirements.
    """
    out_path = None if out is None else os.fspath(out)
    raw = _skyfleet.montecarlo(os.fspath(scene), samples, seed, int(threads), out_path, plots, record, sampling)
    return StudyResult(raw, out_path)
