"""Build hook: the wheel must carry the front-end bundle that `npm run build` writes.

Building the wheel never runs npm. When the bundle is missing (a fresh clone where `npm run build`
has not run yet), the build stops here with what to do, instead of producing a wheel whose widget
cannot load.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface

STATIC = Path("src", "brain_volume_viewer", "static")
REQUIRED = ("widget.js", "attributes.json")


class CustomBuildHook(BuildHookInterface):  # type: ignore[type-arg]
    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        static = Path(self.root, STATIC)
        missing = [name for name in REQUIRED if not (static / name).is_file()]
        if missing:
            raise RuntimeError(
                f"brain-volume-viewer: {', '.join(str(STATIC / m) for m in missing)} not found. "
                "They are built from the TypeScript sources: run `npm ci && npm run build` in the "
                "repository root (the folder above python/), then build the wheel again."
            )
