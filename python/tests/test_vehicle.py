"""The package's numbers are the CLI's `--json` numbers; errors carry field paths; dicts round-trip."""

import json
import threading
import time

import numpy as np
import pytest

import clusterflex as cf
from conftest import RV1


def test_modes_equal_the_cli_json(rv1, cli):
    modes = rv1.modes(n=4)
    assert modes.json == json.loads(cli("modes", RV1, "--modes", "4", "--json"))
    expected = [m["frequency_hz"] for m in modes.json["modes"] if m["kind"] == "elastic"]
    assert modes.frequency_hz.tolist() == expected
    assert modes.energy_share.shape == (4, 3)
    core = modes.shapes["core"]
    assert core["displacement"].shape == (4, core["station"].size)
    assert core["slope"].shape == core["displacement"].shape


def test_poles_and_margins_equal_the_cli_json(rv1, cli):
    poles = rv1.poles(n_modes=8)
    cli_poles = json.loads(cli("poles", RV1, "--modes", "8", "--json"))
    assert {k: v for k, v in poles.items() if not k.endswith("_array")} == cli_poles
    assert poles["closed_loop_array"].dtype == complex
    assert rv1.margins(n_modes=8) == json.loads(cli("margins", RV1, "--modes", "8", "--json"))


def test_slosh_equals_the_cli_json(rv1, cli):
    assert rv1.slosh() == json.loads(cli("slosh", RV1, "--json"))


def test_linear_model_equals_the_cli_export(rv1, cli, tmp_path):
    model = rv1.linearize(n_modes=6, slosh=False)
    cli("linearize", RV1, "--modes", "6", "--slosh", "off", "--out", tmp_path / "lin")
    exported = json.loads((tmp_path / "lin" / "linear_model.json").read_text())
    assert model.json == exported
    n = len(model.states)
    assert model.A.shape == (n, n) and model.B.shape == (n, len(model.inputs))
    assert model.C.shape == (len(model.outputs), n) and model.D.shape == (len(model.outputs), len(model.inputs))
    assert model.A.tolist() == exported["a"]
    assert len(model.state_units) == n and all(model.state_units)


def test_simulation_equals_the_cli_output(rv1, cli, tmp_path):
    sim = rv1.simulate(n_modes=6, duration=2.0)
    assert sim.summary == json.loads(cli("simulate", RV1, "--modes", "6", "--duration", "2", "--json"))
    cli("simulate", RV1, "--modes", "6", "--duration", "2", "--out", tmp_path / "sim")
    header, *rows = (tmp_path / "sim" / "simulate.csv").read_text().splitlines()
    names = header.split(",")
    table = np.array([[float(c) for c in r.split(",")] for r in rows])
    assert np.array_equal(sim.time, table[:, 0])
    for j, name in enumerate(names[1:], start=1):
        assert np.array_equal(sim.channels[name], table[:, j]), name


def test_check_gives_the_mass_properties(rv1, cli):
    check = rv1.check()
    line = cli("check", RV1).splitlines()[0]
    assert f"mass {check['mass']:.1f} kg" in line
    assert check["bodies"] == 3


def test_from_file_to_dict_from_dict_round_trip(rv1):
    document = rv1.to_dict()
    again = cf.Vehicle.from_dict(document)
    assert again.to_dict() == document
    assert again.modes(n=3).json == rv1.modes(n=3).json
    json_vehicle = cf.Vehicle.from_file(RV1.with_suffix(".json"))
    assert json_vehicle.modes(n=3).frequency_hz.tolist() == rv1.modes(n=3).frequency_hz.tolist()


def test_errors_carry_field_paths(rv1):
    document = rv1.to_dict()
    document["flight"]["velocity"] = -1.0
    document["bodies"][0]["length"] = -2.0
    with pytest.raises(cf.VehicleError) as error:
        cf.Vehicle.from_dict(document, "broken.toml")
    assert "bodies[0].length" in error.value.paths and "flight.velocity" in error.value.paths
    assert error.value.file == "broken.toml"
    assert "broken.toml: flight.velocity" in str(error.value)
    document = rv1.to_dict()
    document["flight"]["colour"] = 1
    with pytest.raises(cf.VehicleError) as error:
        cf.Vehicle.from_dict(document)
    assert error.value.paths == ["flight.colour"] and "unknown field" in str(error.value)


def test_bad_arguments_are_value_errors(rv1):
    with pytest.raises(ValueError, match="allowed"):
        rv1.modes(model="triple")


def test_the_gil_is_released_while_computing(rv1):
    """A Python thread keeps counting while a margins analysis runs in the main thread: with the GIL held
    it could not run at all during the call (a few increments at most, at the switches around it)."""
    count = [0]
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1

    thread = threading.Thread(target=counter)
    thread.start()
    time.sleep(0.05)
    before = count[0]
    start = time.perf_counter()
    rv1.margins(points=20000)
    elapsed = time.perf_counter() - start
    during = count[0] - before
    stop.set()
    thread.join()
    assert elapsed > 0.01, elapsed
    assert during > 10000, (during, elapsed)
