"""Scenarios: the JSON the CLI reads, its presets, and refusals naming the field."""

import json
import pickle

import pytest

import clpt
from conftest import clpt_fails, clpt_json, clpt_cli


def test_presets_are_the_clis():
    listed = clpt_cli("presets").split()
    for name in clpt.presets():
        assert name in listed
        assert clpt.preset(name).to_dict() == clpt_json("preset", name)


def test_round_trip_and_pickle():
    s = clpt.preset("simulation-2")
    assert clpt.Scenario.from_json(s.to_json()) == s
    assert clpt.Scenario.from_dict(s.to_dict()) == s
    assert pickle.loads(pickle.dumps(s)) == s
    t = s.replace(speed=0.5, bias={"velocity": [0.01, 0.0]})
    assert t.to_dict()["speed"] == 0.5
    assert t != s


@pytest.mark.parametrize(
    "change, field",
    [
        ({"speed": -1.0}, "speed"),
        ({"dt_s": 0.0}, "dt_s"),
        ({"duration_s": -5.0}, "duration_s"),
        ({"speed_m_s": 1.0}, "speed_m_s"),
    ],
)
def test_refusals_name_the_field_as_the_cli_does(tmp_path, change, field):
    d = {**clpt.preset("simulation-1").to_dict(), **change}
    text = json.dumps(d)
    with pytest.raises(clpt.ScenarioError) as e:
        clpt.Scenario.from_json(text)
    assert isinstance(e.value, ValueError)
    assert e.value.field == field
    p = tmp_path / "bad.json"
    p.write_text(text)
    cli = clpt_fails("validate", p)
    # The CLI prefixes the path; the message is the same.
    assert cli.endswith(str(e.value)), (cli, str(e.value))


def test_not_json_and_unknown_preset():
    with pytest.raises(clpt.ScenarioError):
        clpt.Scenario.from_json("{ not json")
    with pytest.raises(clpt.ClptError, match="simulation-1"):
        clpt.preset("no-such-preset")
    with pytest.raises(clpt.ClptError):
        clpt.Scenario.from_json(42)
