"""brain-volume-viewer in notebooks: the `<brain-volume-viewer>` web component as an anywidget."""

from .sources import Url
from .viewer import SnapshotPending, Viewer

__version__ = "0.1.0"
__all__ = ["SnapshotPending", "Url", "Viewer", "__version__"]
