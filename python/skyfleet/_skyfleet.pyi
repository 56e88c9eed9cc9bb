"""Type stubs of the native module skyfleet._skyfleet (python/src/lib.rs); the package
skyfleet (python/skyfleet/__init__.py) re-exports and wraps it. See docs/python.md."""

import os
from typing import Any, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str
STATE_NAMES: List[str]
"""The 11 state names, the column order of `Fleet.states()` (skyfleet::model::state)."""
CONTROL_NAMES: List[str]
"""The 4 control names, the column order of `Fleet.controls()`."""

class SkyfleetError(Exception):
    """A skyfleet error; str() is the command line's one-line message (FILE:LINE:COLUMN: … for scenes)."""

class Fleet:
    """A scene's fleet in the engine, stepped from Python (the GIL released while it flies)."""

    @staticmethod
    def from_scene(
        path: Union[str, os.PathLike[str]],
        threads: int = 1,
        record: Optional[Union[str, os.PathLike[str]]] = None,
        force: bool = False,
    ) -> "Fleet":
        """The fleet of a scene file (groups, trims, dispersions, plans, autopilots) on `threads` worker threads;
        with `record`, recorded to that MCAP file as `skyfleet run --out` does. `record` is checked as `--out`
        is (SkyfleetError when it is an input of the run or a folder, or when an unrecovered `record.part`
        of an interrupted run is there and `force` is False, as `--force`)."""
    def step(self, n: int = 1) -> None:
        """Flies n steps of dt_s (GIL released; Ctrl-C stops between steps)."""
    def finish_recording(self) -> Optional[Dict[str, Any]]:
        """Finishes the recording: path, bytes, layout, blueprint; None when not recording."""
    def __enter__(self) -> "Fleet": ...
    def __exit__(self, kind: Any, value: Any, traceback: Any) -> bool:
        """Finishes the recording."""
    def states(self) -> npt.NDArray[np.float64]:
        """(N, 11) states in id order, columns STATE_NAMES."""
    def statuses(self) -> List[str]:
        """Each aircraft's status: flying, landed, limit_exceeded, diverged, above_ceiling or airspeed_not_positive."""
    def controls(self) -> npt.NDArray[np.float64]:
        """(N, 4) control inputs in id order, columns CONTROL_NAMES."""
    def set_controls(self, controls: npt.NDArray[np.float64]) -> None:
        """Sets every aircraft's inputs from an (N, 4) float64 array (plans and autopilots replace theirs each step)."""
    def events(self) -> List[Dict[str, Any]]:
        """Events so far: aircraft, kind, time_s, state (11 floats)."""
    @property
    def time_s(self) -> float:
        """Simulated time at the start of the next step, s."""
    @property
    def aircraft_count(self) -> int: ...
    @property
    def dt_s(self) -> float:
        """The step, s."""
    @property
    def scene_steps(self) -> int:
        """The scene's duration_s in steps."""

def solve_condition(answer: str, aircraft: str, altitude_m: float, **condition: Any) -> Dict[str, Any]:
    """`trim --json` (answer "trim") or `linearize --json` (answer "linearize") as a dict."""

def atmosphere(altitudes_m: List[float], machs: Optional[List[float]], geopotential: bool, tropopause: str) -> Dict[str, npt.NDArray[np.float64]]:
    """The columns of `skyfleet atmosphere`."""

def montecarlo(
    scene: str, samples: Optional[int], seed: Optional[int], threads: int, out: Optional[str], plots: bool, record: bool, sampling: Optional[str]
) -> Dict[str, Any]:
    """The study's columns, sample, status, values and summary."""

def _testing_panic(message: str, detached: bool = False) -> None:
    """Test-only: panics inside the binding (GIL released when `detached`); raises SkyfleetError("internal error: MESSAGE")."""
