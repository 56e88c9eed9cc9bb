"""skyfleet.Fleet against `skyfleet run --trace`: the same states at the same times."""

import csv
import threading
import time
from collections import defaultdict

import numpy as np
import pytest

import skyfleet
from conftest import REPO, cli_error, run_cli

QUICKSTART = REPO / "scenes" / "quickstart.toml"
MALFORMED = REPO / "tests" / "malformed_scenes"


def trace_of(scene, tmp_path, duration_s):
    """The CLI's trace: {t_s: {id: (state row, status)}}."""
    path = tmp_path / "trace.csv"
    run_cli("run", scene, "--no-record", "--quiet", "--threads", 1, "--duration", duration_s, "--trace", path)
    by_time = defaultdict(dict)
    with open(path, newline="") as file:
        reader = csv.reader(file)
        header = next(reader)
        assert header[2:-1] == skyfleet.STATE_NAMES
        for row in reader:
            by_time[float(row[0])][int(row[1])] = (np.array([float(v) for v in row[2:-1]]), row[-1])
    return by_time


@pytest.mark.parametrize("threads", [1, 2])
def test_states_equal_the_cli_trace_at_the_same_times(tmp_path, threads):
    trace = trace_of(QUICKSTART, tmp_path, 8.0)
    fleet = skyfleet.Fleet.from_scene(QUICKSTART, threads=threads)
    assert fleet.aircraft_count == 12 and fleet.dt_s == 0.01
    compared = 0
    for time_s in sorted(trace):
        while fleet.time_s < time_s:
            fleet.step()
        assert fleet.time_s == time_s
        states, statuses = fleet.states(), fleet.statuses()
        assert states.shape == (12, 11) and states.dtype == np.float64
        for aircraft, (expected, status) in trace[time_s].items():
            assert np.array_equal(states[aircraft], expected), (time_s, aircraft)
            assert statuses[aircraft] == status
            compared += 1
    assert len(trace) == 401 and compared == 401 * len(trace[0.0])


def test_step_n_equals_n_single_steps():
    one_by_one = skyfleet.Fleet.from_scene(QUICKSTART)
    for _ in range(30):
        one_by_one.step()
    at_once = skyfleet.Fleet.from_scene(QUICKSTART)
    at_once.step(30)
    assert at_once.time_s == one_by_one.time_s == 0.3
    assert np.array_equal(at_once.states(), one_by_one.states())


def test_set_controls_closes_the_loop_from_python():
    fleet = skyfleet.Fleet.from_scene(QUICKSTART)
    controls = fleet.controls()
    assert controls.shape == (12, 4)
    held = skyfleet.Fleet.from_scene(QUICKSTART)
    fleet.set_controls(controls)
    assert np.array_equal(fleet.controls(), controls)
    # The business jets (ids 8-11) hold their inputs: more fuel changes their flight.
    pushed = controls.copy()
    pushed[8:, 0] = np.minimum(pushed[8:, 0] + 0.2, 1.0)
    fleet.set_controls(pushed)
    assert np.array_equal(fleet.controls()[8:], pushed[8:])
    fleet.step(200)
    held.step(200)
    assert np.array_equal(fleet.states()[:8], held.states()[:8])
    speed = skyfleet.STATE_NAMES.index("airspeed_mps")
    assert np.all(fleet.states()[8:, speed] > held.states()[8:, speed])


def test_set_controls_refuses_a_wrong_shape():
    fleet = skyfleet.Fleet.from_scene(QUICKSTART)
    with pytest.raises(skyfleet.SkyfleetError, match=r"expected shape \(12, 4\)"):
        fleet.set_controls(np.zeros((11, 4)))
    with pytest.raises(skyfleet.SkyfleetError, match="not a finite"):
        fleet.set_controls(np.full((12, 4), np.nan))


def test_step_releases_the_gil():
    fleet = skyfleet.Fleet.from_scene(REPO / "scenes" / "fleet_100k.toml", threads=1)
    flying = threading.Thread(target=fleet.step, args=(5,))
    ticks = 0
    flying.start()
    while flying.is_alive():
        ticks += 1
        time.sleep(0.001)
    flying.join()
    assert fleet.time_s == 0.05
    assert ticks > 20, f"the main thread ran only {ticks} times while the fleet flew"


def test_events_are_reported(tmp_path):
    # The glide ends on the ground: one ground_contact event.
    fleet = skyfleet.Fleet.from_scene(REPO / "scenes" / "glide.toml")
    fleet.step(fleet.scene_steps)
    events = fleet.events()
    kinds = [event["kind"] for event in events]
    assert "ground_contact" in kinds, kinds
    contact = events[kinds.index("ground_contact")]
    assert contact["aircraft"] == 0 and contact["state"].shape == (11,)
    assert fleet.statuses() == ["landed"]


@pytest.mark.parametrize("name", ["05_mach_too_high.toml", "01_syntax_error.toml", "29_untrimmable_speed.toml", "13_missing_aircraft_file.toml"])
def test_scene_errors_raise_the_cli_message(name):
    expected = cli_error("run", MALFORMED / name, "--no-record")
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.Fleet.from_scene(MALFORMED / name)
    assert str(error.value) == expected
    assert ":" in expected


def test_bad_threads_are_refused():
    with pytest.raises(skyfleet.SkyfleetError, match=r"threads 0 is outside \[1, 256\]"):
        skyfleet.Fleet.from_scene(QUICKSTART, threads=0)


def test_recording_equals_the_cli_recording_byte_for_byte(tmp_path, monkeypatch):
    # Relative paths as the CLI is given them: the scene's path is in the file's metadata.
    monkeypatch.chdir(REPO)
    run_cli("run", "scenes/quickstart.toml", "--quiet", "--threads", 2, "--duration", 2, "--out", tmp_path / "cli.mcap")
    with skyfleet.Fleet.from_scene("scenes/quickstart.toml", threads=2, record=tmp_path / "python.mcap") as fleet:
        fleet.step(200)
    assert fleet.finish_recording() is None  # finished when the with block ended
    cli, python = (tmp_path / "cli.mcap").read_bytes(), (tmp_path / "python.mcap").read_bytes()
    assert len(python) > 10_000 and python == cli
    assert not (tmp_path / "python.mcap.part").exists()
    inspected = run_cli("inspect", tmp_path / "python.mcap").stdout
    assert "/fleet/state" in inspected


def test_finish_recording_reports_the_files(tmp_path):
    fleet = skyfleet.Fleet.from_scene(QUICKSTART, record=tmp_path / "run.mcap")
    fleet.step(10)
    summary = fleet.finish_recording()
    assert summary["path"] == str(tmp_path / "run.mcap") and summary["bytes"] == (tmp_path / "run.mcap").stat().st_size
    assert summary["layout"].endswith(".foxglove-layout.json") and summary["blueprint"].endswith(".rbl")
