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


def rel(name, value, expected, tolerance):
    """|value − expected| ≤ tolerance · |expected| (SPEC_NOTES §5: rel 1e-6 through a solver)."""
    assert isinstance(value, float), name
    assert abs(value - expected) <= tolerance * abs(expected), f"{name}: {value!r}, SPEC_NOTES §6 {expected!r}"


def test_trim_of_the_builtin_transport_by_name_is_the_spec6_level_trim():
    # SPEC_NOTES §6 (g = g0): 5000 m geometric, M 0.6. The same values tests/suite/trim.rs asserts.
    point = skyfleet.trim(aircraft="transport", altitude_m=5000.0, mach=0.6)
    assert point["aircraft"] == "transport"
    rel("V", point["true_airspeed_mps"], 192.327244, 1e-8)
    rel("Q", point["dynamic_pressure_pa"], 13620.1621, 1e-8)
    rel("alpha", point["alpha_rad"], 0.0448622163, 1e-6)
    rel("tail", point["tail_rad"], -0.00704650395, 1e-6)
    rel("omega", point["engine_speed"], 0.859842595, 1e-6)
    rel("f", point["fuel_demand"], 0.663622227, 1e-6)
    rel("D", point["drag_n"], 31824.3155, 1e-6)
    rel("N", point["thrust_n"], 31824.3155, 1e-6)
    rel("W", point["weight_n"], 392266.0, 1e-9)
    rel("L", point["lift_n"], 392266.0, 1e-9)
    rel("C_L", point["lift_coefficient"], 0.303162016, 1e-6)
    rel("C_D", point["drag_coefficient"], 0.0245953604, 1e-6)
    rel("C_LW", point["wing_lift_coefficient"], 0.272845814, 1e-6)
    rel("C_LT", point["tail_lift_coefficient"], 0.120001631, 1e-6)
    rel("Omega", point["shaft_speed_rpm"], 7289.483, 1e-6)
    rel("fuel flow", point["fuel_flow_kgps"], 3 * 0.300098509, 1e-6)
    assert point["residual_norm"] < 1e-9
    # Level, wings level, unaccelerated: the state the trim reports.
    state = point["state"]
    assert state["altitude_m"] == 5000.0
    assert state["bank_rad"] == 0.0 and state["flight_path_rad"] == 0.0 and state["pitch_rate_radps"] == 0.0
    assert state["airspeed_mps"] == point["true_airspeed_mps"] and state["alpha_rad"] == point["alpha_rad"]
    # By name or by the shipped file: the same aircraft, the same trim to the last bit.
    by_file = skyfleet.trim(TRANSPORT, altitude_m=5000.0, mach=0.6)
    assert {k: v for k, v in point.items() if k != "aircraft"} == {k: v for k, v in by_file.items() if k != "aircraft"}
