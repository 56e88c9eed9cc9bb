"""Python names the states and controls as every other output does (issue #17): as the trace
CSV header, `trim --json` and `linearize --json` (tests/suite/field_names.rs ties those to the MCAP
schemas and to the `State` and `Controls` fields)."""

import json

import skyfleet
from conftest import REPO, run_cli


def test_state_and_control_names_are_the_cli_outputs_names(tmp_path):
    linear = json.loads(run_cli("linearize", "--aircraft", "transport", "--altitude", 5000, "--mach", 0.6, "--json").stdout)
    assert skyfleet.STATE_NAMES == linear["states"]
    assert skyfleet.CONTROL_NAMES == linear["inputs"]
    trace = tmp_path / "trace.csv"
    run_cli("run", REPO / "scenes" / "quickstart.toml", "--no-record", "--quiet", "--threads", 1, "--duration", 1, "--trace", trace)
    header = trace.read_text().splitlines()[0].split(",")
    assert header == ["t_s", "id", *skyfleet.STATE_NAMES, "status"]
    assert skyfleet.STATE_NAMES[9] == "altitude_m" and skyfleet.CONTROL_NAMES[1] == "tail_rad"


def test_python_trim_names_the_state_and_controls_as_the_cli():
    python = skyfleet.trim("transport", altitude_m=5000.0, mach=0.6)
    assert sorted(python["state"]) == sorted(skyfleet.STATE_NAMES)
    assert sorted(python["controls"]) == sorted(skyfleet.CONTROL_NAMES)
    assert python["engine_speed"] == python["state"]["engine_speed"]
    assert python["fuel_demand"] == python["controls"]["fuel_demand"]
