"""Fleet.from_scene(record=…) gets the checks of `skyfleet run --out` (skyfleet::outputs): the
same one-line messages, naming `record` and `force=True` where the CLI names --out and --force."""

import shutil

import pytest

import skyfleet
from conftest import REPO, cli_error, run_cli


@pytest.fixture
def scene(tmp_path):
    """A copy of the quickstart scene and its aircraft files; returns the scene's path."""
    (tmp_path / "aircraft").mkdir()
    shutil.copy(REPO / "scenes" / "quickstart.toml", tmp_path / "quickstart.toml")
    for aircraft in ("transport", "bizjet"):
        shutil.copy(REPO / "scenes" / "aircraft" / f"{aircraft}.toml", tmp_path / "aircraft" / f"{aircraft}.toml")
    return tmp_path / "quickstart.toml"


def refusal(scene, record, **keywords):
    with pytest.raises(skyfleet.SkyfleetError) as error:
        skyfleet.Fleet.from_scene(scene, record=record, **keywords)
    return str(error.value)


@pytest.mark.parametrize("target", ["quickstart.toml", "aircraft/transport.toml", "aircraft"])
def test_record_never_replaces_an_input_or_names_a_folder(scene, target):
    inputs = {path: path.read_bytes() for path in scene.parent.rglob("*.toml")}
    record = scene.parent / target
    expected = cli_error("run", scene, "--quiet", "--duration", "0.1", "--out", record)
    message = refusal(scene, record)
    assert message == expected.replace("--out ", "record ", 1)
    assert message.startswith(f"record {record} ") and ("would replace an input of this run" in message or message.endswith("is a folder: name a file"))
    assert {path: path.read_bytes() for path in scene.parent.rglob("*.toml")} == inputs
    assert sorted(p.name for p in scene.parent.rglob("*")) == ["aircraft", "bizjet.toml", "quickstart.toml", "transport.toml"]


def test_an_unrecovered_part_is_kept_unless_forced(scene, tmp_path):
    record = tmp_path / "out" / "run.mcap"
    record.parent.mkdir()
    part = tmp_path / "out" / "run.mcap.part"
    part.write_bytes(b"the flushed half of a killed run")
    expected = cli_error("run", scene, "--quiet", "--duration", "0.1", "--out", record)
    message = refusal(scene, record)
    assert message == expected.replace("--force", "force=True")
    assert message == f"{part} is an unfinished recording of an interrupted run: `skyfleet recover {part}` rescues it, or force=True replaces it"
    assert part.read_bytes() == b"the flushed half of a killed run" and not record.exists()
    with skyfleet.Fleet.from_scene(scene, record=record, force=True) as fleet:
        fleet.step(10)
    assert not part.exists() and record.read_bytes()[:8] == b"\x89MCAP0\r\n"
    assert "/fleet/state" in run_cli("inspect", record).stdout
