"""Where a default lives: the typed schema gives every key its default, conf/ holds what the
commands run, and every value where ``fbcl train``'s composed config departs from the schema is
listed in docs/architecture.md ("Where a default lives"). This test keeps that table true."""

from __future__ import annotations

import json
import re

from conftest import REPO
from omegaconf import OmegaConf

from fbcl.config.loader import load_config
from fbcl.config.schema import schema_defaults
from fbcl.tracking.params import flatten

TABLE = re.compile(r"<!-- departures: begin.*?-->\n(.*?)<!-- departures: end -->", re.S)
# Keys a command fills at run time or that only say where records go; not defaults of the experiment
NOT_DEFAULTS = ("hydra", "logger")
# the held-out suite is data the schema has no default for: conf/test/heldout.yaml


def _departures() -> dict[str, tuple[object, object]]:
    composed = flatten(OmegaConf.to_container(load_config([]), resolve=True))  # type: ignore[arg-type]
    schema = flatten(schema_defaults())
    keys = (set(composed) | set(schema)) - {k for k in set(composed) | set(schema) if k.split(".")[0] in NOT_DEFAULTS}
    # a group node the schema leaves null but conf/ fills (policy.apf) is one departure, not one per field
    nulls = {k for k in schema if schema[k] is None and any(c.startswith(k + ".") for c in composed)}
    out: dict[str, tuple[object, object]] = {}
    for key in sorted(keys):
        parent = next((n for n in nulls if key.startswith(n + ".")), None)
        if parent is not None:
            out[parent] = (None, "data")
        elif key in nulls:
            out[key] = (None, "data")
        elif schema.get(key, "<absent>") != composed.get(key, "<absent>"):
            out[key] = (schema.get(key, "<absent>"), composed.get(key, "<absent>"))
    return out


def _documented() -> dict[str, tuple[str, str]]:
    text = (REPO / "docs" / "architecture.md").read_text()
    match = TABLE.search(text)
    assert match, "docs/architecture.md lost its departures table markers"
    rows = {}
    for line in match.group(1).strip().splitlines()[2:]:
        key, schema, composed, _why = (cell.strip() for cell in line.strip("|").split("|"))
        rows[key.strip("`")] = (schema.strip("`"), composed.strip("`"))
    return rows


def _cell(value: object) -> str:
    return json.dumps(value)


def test_every_departure_from_the_schema_is_documented_and_every_documented_one_is_real():
    found = _departures()
    documented = _documented()
    missing = sorted(set(found) - set(documented))
    stale = sorted(set(documented) - set(found))
    assert not missing, f"departures from the schema not in docs/architecture.md: {missing}"
    assert not stale, f"docs/architecture.md lists departures that are not there: {stale}"


def test_the_documented_values_are_the_schema_s_and_the_composed_config_s():
    found = _departures()
    for key, (schema_cell, composed_cell) in _documented().items():
        schema_value, composed_value = found[key]
        assert schema_cell == _cell(schema_value), (key, schema_cell, schema_value)
        if composed_cell != "data":  # structured data (lists of actions, layouts) is named, not spelled out
            assert composed_cell == _cell(composed_value), (key, composed_cell, composed_value)
        else:
            assert composed_value != schema_value, key


def test_a_key_a_group_file_leaves_out_keeps_the_schema_s_default():
    """conf/agent/dqn.yaml lists only what a reader must know; the rest is the schema's."""
    agent = OmegaConf.to_container(load_config([]).agent, resolve=True)
    listed = OmegaConf.to_container(OmegaConf.load(REPO / "conf" / "agent" / "dqn.yaml"), resolve=True)
    assert isinstance(agent, dict) and isinstance(listed, dict)
    assert len(listed) <= 24
    for key in set(agent) - set(listed):
        assert agent[key] == schema_defaults()["agent"][key], key
