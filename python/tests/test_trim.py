"""skyfleet.trim and skyfleet.linearize against `skyfleet trim --json` / `linearize --json`."""

import json

import numpy as np
import pytest

import skyfleet
from conftest import AIRCRAFT, cli_error, run_cli

TRANSPORT = AIRCRAFT / "transport.toml"
BIZJET = AIRCRAFT / "bizjet.toml"

# (aircraft, altitude_m, python keyword arguments, CLI flags)
CONDITIONS = [
    (TRANSPORT, 5000.0, {"mach": 0.6}, ["--mach", "0.6"]),
    (TRANSPORT, 6000.0, {"tas_mps": 200.0, "bank_deg": 30.0}, ["--tas", "200", "--bank", "30"]),
    (TRANSPORT, 3000.0, {"cas_mps": 160.0, "flight_path_deg": 2.5}, ["--cas", "160", "--gamma", "2.5"]),
    (BIZJET, 6000.0, {"eas_mps": 140.0, "flight_path_deg": -3.0}, ["--eas", "140", "--gamma", "-3"]),
    (BIZJET, 6000.0, {"cas_mps": 150.0, "turn_rate_degps": 2.0}, ["--cas", "150", "--turn-rate", "2"]),
]


@pytest.mark.parametrize("aircraft,altitude_m,kwargs,flags", CONDITIONS)
def test_trim_equals_the_cli_json_to_the_last_bit(aircraft, altitude_m, kwargs, flags):
    cli = json.loads(run_cli("trim", "--aircraft", aircraft, "--altitude", altitude_m, *flags, "--json").stdout)
    python = skyfleet.trim(aircraft, altitude_m=altitude_m, **kwargs)
    assert list(python) == list(cli)
    for key in ("alpha_rad", "tail_rad", "engine_speed", "thrust_n", "residual_norm"):
        assert isinstance(python[key], float) and python[key] == cli[key], key
    assert python == cli


def test_trim_state_and_controls_are_named_in_the_engine_order():
    point = skyfleet.trim(TRANSPORT, altitude_m=5000.0, mach=0.6)
    # As in `trim --json`, whose objects list their keys sorted.
    assert list(point["state"]) == sorted(skyfleet.STATE_NAMES)
    assert list(point["controls"]) == sorted(skyfleet.CONTROL_NAMES)
    assert len(skyfleet.STATE_NAMES) == 11 and len(skyfleet.CONTROL_NAMES) == 4


def test_no_equilibrium_raises_the_cli_message():
    expected = cli_error("trim", "--aircraft", TRANSPORT, "--altitude", 5000, "--mach", 0.1)
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.trim(TRANSPORT, altitude_m=5000.0, mach=0.1)
    assert str(error.value) == expected


def test_a_missing_aircraft_file_raises_the_cli_message():
    missing = AIRCRAFT / "no_such_aircraft.toml"
    expected = cli_error("trim", "--aircraft", missing, "--altitude", 5000, "--mach", 0.6)
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.trim(missing, altitude_m=5000.0, mach=0.6)
    assert str(error.value) == expected


def test_exactly_one_speed_is_required():
    with pytest.raises(skyfleet.SkyfleetError, match="exactly one of mach"):
        skyfleet.trim(TRANSPORT, altitude_m=5000.0)
    with pytest.raises(skyfleet.SkyfleetError, match="exactly one of mach"):
        skyfleet.trim(TRANSPORT, altitude_m=5000.0, mach=0.6, tas_mps=190.0)


def test_linearize_matrices_and_modes_equal_the_cli_json():
    cli = json.loads(run_cli("linearize", "--aircraft", TRANSPORT, "--altitude", 5000, "--mach", 0.6, "--json").stdout)
    python = skyfleet.linearize(TRANSPORT, altitude_m=5000.0, mach=0.6)
    assert python["trim"] == cli["trim"]
    assert set(python["matrices"]) == set(cli["matrices"])
    for name, matrix in cli["matrices"].items():
        values = python["matrices"][name]
        assert values.dtype == np.float64 and values.shape == (len(matrix["rows"]), len(matrix["columns"]))
        assert np.array_equal(values, np.array(matrix["values"])), name
        assert python["labels"][name] == {"rows": matrix["rows"], "columns": matrix["columns"]}
    assert python["matrices"]["A_prime"].shape == (11, 11)
    for system, pairs in cli["eigenvalues"].items():
        assert np.array_equal(python["eigenvalues"][system], np.array([complex(re, im) for re, im in pairs]))
    for system, modes in cli["modes"].items():
        assert [m["name"] for m in python["modes"][system]] == [m["name"] for m in modes]
        for py_mode, cli_mode in zip(python["modes"][system], modes):
            assert py_mode["eigenvalue"] == complex(*cli_mode["eigenvalue"])
            assert py_mode["damping_ratio"] == cli_mode["damping_ratio"]
    names = [m["name"] for m in python["modes"]["longitudinal"]]
    assert "short period" in names and "phugoid" in names, names

