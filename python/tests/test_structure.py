"""The structural flags of every command that takes `--connection` (`--model core-only`, `--kinematics`,
`--formulation`, `--core-modes`, `--booster-modes`) as keyword arguments: the same numbers as the CLI's."""

import json

import numpy as np
import pytest

import clusterflex as cf
from conftest import RV1

# (keyword arguments, the CLI's flags)
VARIANTS = [
    ({"kinematics": "chord"}, ["--kinematics", "chord"]),
    ({"kinematics": "pin"}, ["--kinematics", "pin"]),
    ({"model": "core-only"}, ["--model", "core-only"]),
    ({"formulation": "finite-element"}, ["--formulation", "finite-element"]),
    ({"formulation": "component-modes", "kinematics": "chord"},
     ["--formulation", "component-modes", "--kinematics", "chord"]),
    ({"formulation": "component-modes", "kinematics": "chord", "core_modes": 12, "booster_modes": 4},
     ["--formulation", "component-modes", "--kinematics", "chord", "--core-modes", "12", "--booster-modes", "4"]),
]


def elastic_hz(doc):
    return np.array([m["frequency_hz"] for m in doc["modes"] if m["kind"] == "elastic"])


@pytest.mark.parametrize("kwargs,flags", VARIANTS, ids=lambda v: "-".join(map(str, v)) if isinstance(v, list) else None)
def test_modes_equal_the_cli_json_with_the_same_flags(rv1, cli, kwargs, flags):
    modes = rv1.modes(n=4, **kwargs)
    expected = json.loads(cli("modes", RV1, "--modes", "4", "--json", *flags))
    assert modes.json == expected
    np.testing.assert_allclose(modes.frequency_hz, elastic_hz(expected), rtol=1e-12, atol=0)


def test_the_flags_change_the_structure(rv1):
    """Each option reaches the model: RV-1's frequencies move (so the equalities above are not the
    default case compared with itself)."""
    default = rv1.modes(n=4).frequency_hz
    chord = rv1.modes(n=4, kinematics="chord").frequency_hz
    assert abs(chord[1] / default[1] - 1) > 0.1  # 4.90 Hz pinned, 8.50 Hz chord
    core_only = rv1.modes(n=4, model="core-only")
    assert core_only.bodies == ["core"] and core_only.frequency_hz[0] > 1.3 * default[0]
    few = rv1.modes(n=4, kinematics="chord", formulation="component-modes", core_modes=12, booster_modes=4)
    assert few.json["formulation"] == {"name": "component-modes", "core_modes": 12, "booster_modes": 4}
    assert abs(few.frequency_hz[0] / chord[0] - 1) > 1e-6  # truncation shows at N = 12, M = 4


@pytest.mark.parametrize("kwargs,flags", [VARIANTS[0], VARIANTS[2], VARIANTS[4]],
                         ids=["chord", "core-only", "component-modes"])
def test_poles_equal_the_cli_json_with_the_same_flags(rv1, cli, kwargs, flags):
    poles = rv1.poles(n_modes=8, **kwargs)
    expected = json.loads(cli("poles", RV1, "--modes", "8", "--json", *flags))
    assert {k: v for k, v in poles.items() if not k.endswith("_array")} == expected


@pytest.mark.parametrize("kwargs,message", [
    ({"kinematics": "hinge"}, r'kinematics = "hinge": allowed "pin", "chord" or None'),
    ({"model": "core"}, r'model = "core": allowed "multi", "single" or "core-only"'),
    ({"formulation": "fem"}, r'formulation = "fem": allowed "finite-element", "component-modes" or None'),
    ({"connection": "glued"}, r'connection = "glued": allowed "rigid", "elastic" or None'),
])
def test_a_bad_value_is_a_value_error_naming_the_argument(rv1, kwargs, message):
    with pytest.raises(ValueError, match=message):
        rv1.modes(**kwargs)
    with pytest.raises(ValueError, match=message):
        rv1.poles(**kwargs)


def test_bad_mode_counts_are_the_model_tables_problems(rv1):
    with pytest.raises(cf.VehicleError) as error:
        rv1.modes(formulation="component-modes", kinematics="chord", core_modes=1)
    assert error.value.paths == ["model.core_modes"] and "[2, 100000]" in str(error.value)
    with pytest.raises(cf.VehicleError) as error:
        rv1.modes(formulation="finite-element", booster_modes=4)
    assert error.value.paths == ["model.booster_modes"]
    assert isinstance(error.value, ValueError)
