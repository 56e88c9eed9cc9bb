"""skyfleet.atmosphere against `skyfleet atmosphere --format json`."""

import json

import numpy as np
import pytest

import skyfleet
from conftest import cli_error, run_cli

ALTITUDES = [0.0, 1500.0, 5000.0, 11000.0, 15000.5, 20000.0]


def cli_columns(*flags):
    rows = json.loads(run_cli("atmosphere", *flags, "--format", "json").stdout)
    return {name: np.array([row[name] for row in rows]) for name in rows[0]}


def test_columns_equal_the_cli_to_the_last_bit():
    cli = cli_columns("--altitude", ",".join(map(str, ALTITUDES)))
    python = skyfleet.atmosphere(np.array(ALTITUDES))
    # The CLI's column order (its JSON objects list keys sorted).
    assert set(python) == set(cli)
    assert list(python) == ["h_m", "H_m", "T_K", "P_Pa", "rho_kgm3", "a_mps", "delta", "theta", "sigma", "g_invsq_mps2"]
    for name, values in cli.items():
        assert python[name].dtype == np.float64
        assert np.array_equal(python[name], values), name


def test_with_mach_numbers_rows_are_altitude_by_mach_as_the_cli():
    cli = cli_columns("--altitude", "0,11000", "--mach", "0.3,0.8", "--geopotential", "--tropopause", "derived")
    python = skyfleet.atmosphere([0.0, 11000.0], mach=[0.3, 0.8], geopotential=True, tropopause="derived")
    assert set(python) == set(cli) and list(python)[10:12] == ["mach", "tas_mps"]
    assert len(python["tas_mps"]) == 4 and list(python["mach"]) == [0.3, 0.8, 0.3, 0.8]
    for name, values in cli.items():
        assert np.array_equal(python[name], values), name


def test_a_scalar_altitude_gives_one_row():
    table = skyfleet.atmosphere(11000.0, geopotential=True)
    cli = cli_columns("--altitude", "11000", "--geopotential")
    assert table["T_K"].shape == (1,) and table["T_K"][0] == cli["T_K"][0]
    assert abs(table["T_K"][0] - 216.65) < 1e-9


def test_out_of_range_raises_the_cli_message():
    expected = cli_error("atmosphere", "--altitude", "25000")
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.atmosphere([0.0, 25000.0])
    assert str(error.value) == expected
    expected = cli_error("atmosphere", "--altitude", "0", "--mach", "1.2")
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.atmosphere(0.0, mach=1.2)
    assert str(error.value) == expected
