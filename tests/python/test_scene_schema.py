"""The scene schema read by the tool's schema module (spmm.io.schema, the one copy in schemas/):
the shipped scenes pass it, and a slot's `alternatives` (issue 16: the app's swatches) are a
non-empty list of distinct material ids. That each names one of the scene's materials is
src/viewer/validateScene.js's check (tests/unit/sceneAlternatives.test.js): no schema says it."""

import copy
import json
from pathlib import Path

import pytest

from spmm.errors import SPMMError
from spmm.io.schema import SCHEMA_DIR, validate

SCENES = SCHEMA_DIR.parent / "public" / "scenes"
DEMO = json.loads((SCENES / "demo.json").read_text("utf-8"))


@pytest.mark.parametrize("path", sorted(SCENES.glob("*.json")), ids=lambda p: p.name)
def test_shipped_scenes_pass_the_schema(path: Path):
    validate(json.loads(path.read_text("utf-8")), "scene", path.name)


def test_the_demo_offers_alternatives_for_two_slots():
    offered = {a["slot"]: a["alternatives"] for a in DEMO["assignments"] if "alternatives" in a}
    assert offered == {
        "upper": ["denim", "corduroy", "wool-knit"],
        "tongue": ["wool-knit", "denim"],
    }
    declared = {m["id"] for m in DEMO["materials"]}
    assert all(set(ids) <= declared for ids in offered.values())


@pytest.mark.parametrize(
    ("alternatives", "message"),
    [
        ([], "field assignments/0/alternatives: [] should be non-empty"),
        (["denim", "denim"], "field assignments/0/alternatives: ['denim', 'denim'] has non-unique"),
        (["../x"], "field assignments/0/alternatives/0: '../x' does not match"),
        ("denim", "field assignments/0/alternatives: 'denim' is not of type 'array'"),
        ([f"m{i}" for i in range(33)], "'m32'] is too long"),
    ],
)
def test_bad_alternatives_are_refused_naming_the_field(alternatives, message):
    scene = copy.deepcopy(DEMO)
    scene["assignments"][0]["alternatives"] = alternatives
    with pytest.raises(SPMMError, match=r"^demo\.json: ") as caught:
        validate(scene, "scene", "demo.json")
    assert message in str(caught.value)
