"""Scenario.to_dict() is the scenario writer's JSON (scenario_to_json) and loads back to the same
run: for every scenario file under scenarios/ (not the sweeps), simulating the dict gives the
trajectory of simulating the file, bit for bit, and the dict is stable under a second round.
(Passes once scenario_to_json writes the complete scenario.)"""
import json
from pathlib import Path

import numpy as np
import pytest

import ntrailer as nt
from conftest import same_bits

SOURCE = Path(__file__).resolve().parents[2]
# scenarios/maps holds map_server files and planned scenarios (reference.plan), which the
# Python module does not bind yet.
SCENARIOS = sorted(p for p in (SOURCE / "scenarios").rglob("*.yaml")
                   if not {"sweeps", "maps"} & set(p.relative_to(SOURCE / "scenarios").parts))


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: str(p.relative_to(SOURCE / "scenarios")))
def test_to_dict_runs_the_same_trajectory_as_the_file(path):
    sc = nt.load_scenario(str(path))
    as_dict = sc.to_dict()
    assert as_dict == json.loads(nt.scenario_to_json(sc))
    assert nt.load_scenario(as_dict).to_dict() == as_dict, "a second round changes the dict"
    from_file, from_dict = nt.simulate(sc), nt.simulate(as_dict)
    assert from_file.columns == from_dict.columns
    assert len(from_file) == len(from_dict) > 1
    for column in from_file.columns:
        assert same_bits(from_file[column], from_dict[column]), column
    assert np.array_equal(from_file["status"], from_dict["status"])
    assert from_file.summary == from_dict.summary
