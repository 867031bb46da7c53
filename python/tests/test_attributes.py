"""Every attribute in custom-elements.json is a trait of Viewer (or a data argument), and nothing else is."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import traitlets

import brain_volume_viewer
from brain_volume_viewer import Viewer
from brain_volume_viewer.attributes import DATA_ATTRIBUTES, manifest
from brain_volume_viewer.viewer import LAYER_KINDS

TRAIT_CLASSES = {"number": traitlets.Float, "boolean": traitlets.Bool, "string": traitlets.Unicode}


@pytest.fixture(scope="module")
def element_attributes(repo: Path) -> list[dict]:
    path = repo / "custom-elements.json"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `npm run build` in the repository root")
    data = json.loads(path.read_text())
    declarations = [d for m in data["modules"] for d in m.get("declarations", []) if d.get("tagName") == "brain-volume-viewer"]
    assert len(declarations) == 1
    return declarations[0]["attributes"]


def own_synced_traits() -> set[str]:
    """Synced traits Viewer adds to anywidget's (the element's attributes and its private state)."""
    import anywidget

    base = set(anywidget.AnyWidget.class_trait_names(sync=True)) | {"_esm", "_css", "_anywidget_id"}
    return set(Viewer.class_trait_names(sync=True)) - base


def test_every_attribute_is_a_trait_or_a_data_argument(element_attributes: list[dict]) -> None:
    names = {a["name"] for a in element_attributes}
    assert set(DATA_ATTRIBUTES) <= names, "a URL attribute the package maps is gone from the element"
    expected = {n.replace("-", "_") for n in names - set(DATA_ATTRIBUTES)}
    public = {t for t in own_synced_traits() if not t.startswith("_")}
    assert public - expected == set(), "stale traits: no such attribute in custom-elements.json"
    assert expected - public == set(), "attributes of the element without a trait"
    assert set(DATA_ATTRIBUTES.values()) == set(LAYER_KINDS)


def test_trait_types_follow_the_manifest(element_attributes: list[dict]) -> None:
    for a in element_attributes:
        if a["name"] in DATA_ATTRIBUTES:
            continue
        trait = Viewer.class_traits()[a["name"].replace("-", "_")]
        text = a.get("type", {}).get("text", "")
        if text in TRAIT_CLASSES:
            assert type(trait) is TRAIT_CLASSES[text], a["name"]
        elif re.fullmatch(r"('[^']*'\s*\|?\s*)+(null)?", text):
            assert type(trait) is traitlets.Unicode and trait.allow_none == ("null" in text), a["name"]
        assert trait.metadata.get("sync") is True


def test_literal_defaults_match_the_element(element_attributes: list[dict]) -> None:
    viewer = Viewer()
    for a in element_attributes:
        default = a.get("default")
        if a["name"] in DATA_ATTRIBUTES or default is None:
            continue
        value = getattr(viewer, a["name"].replace("-", "_"))
        if re.fullmatch(r"'[^']*'", default):
            assert value == default[1:-1], a["name"]
        elif re.fullmatch(r"-?\d+(\.\d+)?", default):
            assert value == float(default), a["name"]
        elif default in ("true", "false", "null"):
            assert value == {"true": True, "false": False, "null": None}[default], a["name"]


def test_constant_defaults_were_resolved() -> None:
    # opacity and steps default to constants (DEFAULT_OPACITY, DEFAULT_STEPS) in the element's source.
    viewer = Viewer()
    assert viewer.opacity == 6 and viewer.steps == 50


def test_property_names_for_the_front_end(element_attributes: list[dict]) -> None:
    expected = {a["name"].replace("-", "_"): a["fieldName"] for a in element_attributes if a["name"] not in DATA_ATTRIBUTES}
    assert Viewer()._properties == expected


def test_versions_agree(repo: Path) -> None:
    package = json.loads((repo / "package.json").read_text())["version"]
    pyproject = re.search(r'^version = "([^"]+)"', (repo / "python" / "pyproject.toml").read_text(), re.M).group(1)
    assert package == pyproject == brain_volume_viewer.__version__ == manifest()["version"]
