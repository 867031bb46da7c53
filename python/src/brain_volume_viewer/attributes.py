"""The element's attributes as synced traits, from the table `npm run build` writes.

`static/attributes.json` is reduced from the element's `custom-elements.json` at build time (see
scripts/build-python-static.mjs): one entry per attribute with its property name, a type
(`number`, `boolean` or `string`), whether it may be null, and its default. A new attribute of the
element becomes a trait here without editing Python.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any

import traitlets

#: URL attributes of the element: they are the data arguments (which also take local data), not traits.
DATA_ATTRIBUTES = {"src": "volume", "tracts": "tracts", "surfaces": "surfaces", "overlays": "overlays", "network": "network"}

STATIC_MISSING = (
    "brain_volume_viewer: {name} is missing from the package's static folder. In a checkout of the "
    "repository, run `npm ci && npm run build` in its root (it writes python/src/brain_volume_viewer/static/)."
)


@dataclass(frozen=True)
class Attribute:
    """One attribute of `<brain-volume-viewer>`."""

    attribute: str
    property_name: str
    type: str
    nullable: bool
    default: Any

    @property
    def python_name(self) -> str:
        """The element's name in snake_case: `min-tract-length` -> `min_tract_length`."""
        return self.attribute.replace("-", "_")


def static_text(name: str) -> str:
    """A file of the package's static folder, with a clear error when the build did not write it."""
    path = resources.files("brain_volume_viewer").joinpath("static", name)
    if not path.is_file():
        raise FileNotFoundError(STATIC_MISSING.format(name=name))
    return path.read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def manifest() -> dict[str, Any]:
    """The reduced attribute table: {"tag", "version", "attributes": [...]}."""
    return json.loads(static_text("attributes.json"))


def element_attributes() -> list[Attribute]:
    """Every attribute of the element, in the manifest's order."""
    return [
        Attribute(e["attribute"], e["property"], e["type"], e["nullable"], e["default"]) for e in manifest()["attributes"]
    ]


def trait_attributes() -> list[Attribute]:
    """The attributes that are traits (all but the URL ones)."""
    return [a for a in element_attributes() if a.attribute not in DATA_ATTRIBUTES]


def make_trait(attribute: Attribute) -> traitlets.TraitType:  # type: ignore[type-arg]
    """The synced trait of one attribute: Float for numbers (the element's numbers are JS numbers), Bool, Unicode."""
    options: dict[str, Any] = {
        "allow_none": attribute.nullable,
        "help": f"`{attribute.attribute}` of <brain-volume-viewer> (property {attribute.property_name})",
    }
    trait: traitlets.TraitType  # type: ignore[type-arg]
    if attribute.type == "number":
        trait = traitlets.Float(attribute.default, **options)
    elif attribute.type == "boolean":
        trait = traitlets.Bool(attribute.default, **options)
    elif attribute.type == "string":
        trait = traitlets.Unicode(attribute.default, **options)
    else:
        raise ValueError(f"attributes.json: unknown type {attribute.type!r} of {attribute.attribute}")
    return trait.tag(sync=True)


def element_traits(reserved: set[str]) -> dict[str, traitlets.TraitType]:  # type: ignore[type-arg]
    """Traits by snake_case name; a name that would shadow a widget attribute in `reserved` is an error."""
    traits = {}
    for attribute in trait_attributes():
        name = attribute.python_name
        if name in reserved:
            raise RuntimeError(
                f"brain_volume_viewer: the element's attribute {attribute.attribute!r} would shadow the widget's "
                f"own {name!r}: give it a Python name in brain_volume_viewer/attributes.py"
            )
        traits[name] = make_trait(attribute)
    return traits


def property_names() -> dict[str, str]:
    """snake_case trait name -> the element's property name, for the front end."""
    return {a.python_name: a.property_name for a in trait_attributes()}
