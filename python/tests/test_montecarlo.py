"""skyfleet.montecarlo against `skyfleet montecarlo`: the same outcomes.csv and summary.json."""

import csv
import json
import math

import numpy as np
import pytest

import skyfleet
from conftest import REPO, cli_error, run_cli

STUDY = REPO / "scenes" / "studies" / "turn_timing_mc.toml"


@pytest.fixture(scope="module")
def cli_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_study")
    run_cli("montecarlo", STUDY, "--samples", 24, "--seed", 7, "--threads", 1, "--out", out, "--no-plots", "--no-record", "--quiet")
    return out


def test_outcomes_equal_the_cli_outcomes_csv(cli_study):
    study = skyfleet.montecarlo(STUDY, samples=24, seed=7, threads=2)
    with open(cli_study / "outcomes.csv", newline="") as file:
        rows = list(csv.reader(file))
    header, rows = rows[0], rows[1:]
    outcomes = study.outcomes
    assert list(outcomes.keys()) == header and header[:2] == ["sample", "status"]
    assert len(rows) == 24
    assert [int(r[0]) for r in rows] == list(np.asarray(outcomes["sample"]))
    assert [r[1] for r in rows] == list(np.asarray(outcomes["status"]))
    for index, name in enumerate(header[2:], start=2):
        expected = np.array([float(r[index]) if r[index] else math.nan for r in rows])
        assert np.array_equal(np.asarray(outcomes[name], dtype=np.float64), expected, equal_nan=True), name
    assert study.summary == json.loads((cli_study / "summary.json").read_text())


def test_out_writes_the_cli_files_byte_for_byte(cli_study, tmp_path):
    skyfleet.montecarlo(STUDY, samples=24, seed=7, out=tmp_path, plots=False, record=False)
    for name in ("outcomes.csv", "summary.json", "fan.json"):
        assert (tmp_path / name).read_bytes() == (cli_study / name).read_bytes(), name


def test_outcomes_without_pandas_are_numpy_columns(monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("no pandas")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    study = skyfleet.montecarlo(STUDY, samples=4, seed=7)
    assert isinstance(study.outcomes, dict)
    assert list(study.outcomes["sample"]) == [0, 1, 2, 3]
    assert all(isinstance(study.outcomes[name], np.ndarray) for name in study.columns)


def test_a_scene_without_a_study_raises_the_cli_message():
    scene = REPO / "scenes" / "doublet.toml"
    expected = cli_error("montecarlo", scene, "--samples", 4, "--no-plots", "--no-record", "--quiet", "--out", "/tmp/skyfleet-never-written")
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.montecarlo(scene, samples=4)
    assert str(error.value) == expected


def test_zero_samples_raise_the_cli_message():
    expected = cli_error("montecarlo", STUDY, "--samples", 0, "--no-plots", "--no-record", "--quiet", "--out", "/tmp/skyfleet-never-written")
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.montecarlo(STUDY, samples=0)
    assert str(error.value) == expected


def test_a_sampling_plan_gives_the_cli_outcomes(tmp_path):
    out = tmp_path / "cli"
    run_cli("montecarlo", STUDY, "--samples", 16, "--seed", 3, "--sampling", "sobol", "--threads", 1, "--out", out, "--no-plots", "--no-record", "--quiet")
    skyfleet.montecarlo(STUDY, samples=16, seed=3, sampling="sobol", out=tmp_path / "python", plots=False, record=False)
    for name in ("outcomes.csv", "summary.json"):
        assert (tmp_path / "python" / name).read_bytes() == (out / name).read_bytes(), name
    random = skyfleet.montecarlo(STUDY, samples=16, seed=3)
    assert (tmp_path / "python" / "outcomes.csv").read_text() != "" and not np.array_equal(random.values, skyfleet.montecarlo(STUDY, samples=16, seed=3, sampling="sobol").values)


def test_an_unknown_sampling_plan_raises_the_cli_message():
    expected = cli_error("montecarlo", STUDY, "--samples", 4, "--sampling", "halton", "--no-plots", "--no-record", "--quiet", "--out", "/tmp/skyfleet-never-written")
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.montecarlo(STUDY, samples=4, sampling="halton")
    assert str(error.value) == expected
