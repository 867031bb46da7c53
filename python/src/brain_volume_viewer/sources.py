"""Data given to a Viewer, turned into what travels to the browser.

A layer source is either a URL (passed through to the element, which fetches it) or the bytes of a
file the element can read (NIfTI, MGH, TRK, TCK, TRX, FreeSurfer surface/curv, network JSON). Local
data of every kind is serialised here, in Python, to such file bytes; the bytes then travel as a
binary buffer of the widget's state, never as base64 in JSON.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Literal, Optional, Union, cast

import numpy as np

LayerKind = Literal["volume", "tracts", "surfaces", "overlays", "network"]

#: Layer kinds and how many sources the element takes of each today. Multiple volumes and surface
#: layers of their own come with the `<bvv-volume>` / layer children; until then this is the one
#: place that says so.
MAX_SOURCES: dict[LayerKind, Optional[int]] = {
    "volume": 1,
    "tracts": None,
    "surfaces": None,
    "overlays": None,
    "network": 2,
}

URL_SCHEMES = ("http://", "https://", "data:", "blob:")


class Url(str):
    """A URL to pass to the element as it is, also one without a scheme.

    Plain strings are URLs only when they start with ``http://`` or ``https://``; any other string
    is a local path. Wrap a page-relative URL (``Url("/files/data/t1.nii.gz")``, which Jupyter's
    server answers) to send it as a URL instead.
    """


@dataclass(frozen=True)
class LayerSource:
    """One layer's data as it goes to the front end: a URL, or the bytes of a file."""

    kind: LayerKind
    url: Optional[str] = None
    data: Optional[bytes] = None
    #: Where the bytes came from (a file name or a description), for messages.
    name: str = ""

    def to_state(self) -> dict[str, Any]:
        """The widget-state form; ipywidgets sends the bytes as a binary buffer."""
        if self.url is not None:
            return {"url": self.url}
        return {"bytes": self.data, "name": self.name}


def is_url(value: object) -> bool:
    """A string the element should fetch itself (not a local path)."""
    if isinstance(value, Url):
        return True
    return isinstance(value, str) and value.lower().startswith(URL_SCHEMES)


def _read_path(kind: LayerKind, value: Union[str, os.PathLike[str]]) -> LayerSource:
    path = Path(value).expanduser()
    if not path.is_file():
        raise FileNotFoundError(
            f"{kind}: no file at {str(path)!r} (strings are local paths unless they start with "
            "http:// or https://; wrap other URLs in brain_volume_viewer.Url)"
        )
    return LayerSource(kind, data=path.read_bytes(), name=path.name)


def _bytes_of(value: Union[bytes, bytearray, memoryview]) -> bytes:
    return bytes(value) if not isinstance(value, bytes) else value


def _common(kind: LayerKind, value: object) -> Optional[LayerSource]:
    """URL, path or bytes: the same for every kind. None when `value` is none of them."""
    if is_url(value):
        return LayerSource(kind, url=str(value))
    if isinstance(value, (str, os.PathLike)):
        return _read_path(kind, value)
    if isinstance(value, (bytes, bytearray, memoryview)):
        return LayerSource(kind, data=_bytes_of(value), name="bytes")
    return None


# --- volumes ------------------------------------------------------------------------------------

_ARRAY_DTYPES = {
    np.dtype(np.bool_): np.uint8,
    np.dtype(np.float16): np.float32,
}


def _volume_array(array: np.ndarray) -> np.ndarray:
    """An array of a dtype the element reads (uint8 ... int32, float32, float64)."""
    if array.dtype in _ARRAY_DTYPES:
        return array.astype(_ARRAY_DTYPES[array.dtype])
    if array.dtype.kind in "iu" and array.dtype.itemsize == 8:
        info = np.iinfo(np.int32)
        if array.size == 0 or (array.min() >= info.min and array.max() <= info.max):
            return array.astype(np.int32)
        return array.astype(np.float64)
    if array.dtype.kind not in "iuf":
        raise TypeError(f"volume: numpy arrays of dtype {array.dtype} cannot be shown (use integers or floats)")
    return array


def nifti_bytes(array: np.ndarray, affine: Optional[np.ndarray] = None) -> bytes:
    """A NIfTI-1 file of `array` (3D or 4D) with `affine` (voxel index -> RAS+ mm; identity: 1 mm voxels)."""
    import nibabel as nib

    array = np.asanyarray(array)
    if array.ndim not in (3, 4):
        raise ValueError(f"volume: a numpy volume needs 3 or 4 dimensions, not shape {array.shape}")
    matrix = np.eye(4) if affine is None else np.asarray(affine, dtype=np.float64)
    if matrix.shape != (4, 4):
        raise ValueError(f"volume: the affine must be 4x4, not {matrix.shape}")
    return bytes(nib.Nifti1Image(_volume_array(array), matrix).to_bytes())


def volume_source(value: object) -> LayerSource:
    """A volume: URL, path, bytes, a nibabel image, an array, or (array, affine)."""
    common = _common("volume", value)
    if common:
        return common
    import nibabel as nib

    if isinstance(value, (nib.Nifti1Image, nib.Nifti2Image, nib.MGHImage)):
        return LayerSource("volume", data=bytes(value.to_bytes()), name=type(value).__name__)
    if isinstance(value, nib.spatialimages.SpatialImage):
        # Analyze, MINC, PAR/REC, NIfTI pairs: one NIfTI-1 file with the same data and affine.
        return LayerSource("volume", data=nifti_bytes(np.asanyarray(value.dataobj), value.affine), name=type(value).__name__)
    if isinstance(value, np.ndarray):
        return LayerSource("volume", data=nifti_bytes(value), name="array")
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[0], np.ndarray):
        return LayerSource("volume", data=nifti_bytes(value[0], value[1]), name="array")
    raise TypeError(f"volume: cannot show a {type(value).__name__} (give a path, URL, bytes, nibabel image or numpy array)")


# --- tracts -------------------------------------------------------------------------------------


def is_streamlines(value: object) -> bool:
    """A nibabel ArraySequence, or a non-empty list/tuple of (N, 3) arrays: one tractogram's streamlines."""
    from nibabel.streamlines import ArraySequence

    if isinstance(value, ArraySequence):
        return True
    return (
        isinstance(value, (list, tuple))
        and len(value) > 0
        and all(isinstance(s, np.ndarray) and s.ndim == 2 and s.shape[1] == 3 for s in value)
    )


def tck_bytes(tractogram: Any) -> bytes:
    """A TCK file of a nibabel Tractogram (points in RAS+ mm after its affine_to_rasmm)."""
    from nibabel.streamlines import TckFile

    out = io.BytesIO()
    TckFile(tractogram).save(out)
    return out.getvalue()


def tract_source(value: object) -> LayerSource:
    """Tracts: URL, path, bytes, a TrkFile/TckFile/TrxFile-like nibabel object, a Tractogram or streamlines."""
    common = _common("tracts", value)
    if common:
        return common
    from nibabel.streamlines import Tractogram
    from nibabel.streamlines.tractogram_file import TractogramFile

    if isinstance(value, TractogramFile):
        # Written in its own format, with its own header (TRK keeps its voxel space and scalars).
        out = io.BytesIO()
        value.save(out)
        return LayerSource("tracts", data=out.getvalue(), name=type(value).__name__)
    if isinstance(value, Tractogram):
        return LayerSource("tracts", data=tck_bytes(value), name="Tractogram")
    if is_streamlines(value):
        streamlines = [np.asarray(s, dtype=np.float32) for s in cast(Iterable[Any], value)]
        return LayerSource("tracts", data=tck_bytes(Tractogram(streamlines, affine_to_rasmm=np.eye(4))), name="streamlines")
    raise TypeError(
        f"tracts: cannot show a {type(value).__name__} (give a path, URL, bytes, a nibabel Tractogram, "
        "TrkFile or TckFile, or a list of (N, 3) arrays in RAS+ mm)"
    )


# --- surfaces, overlays, network -----------------------------------------------------------------


def freesurfer_surface_bytes(vertices: np.ndarray, faces: np.ndarray) -> bytes:
    """A FreeSurfer triangle surface file (vertices in mm, faces as vertex indices)."""
    from nibabel.freesurfer import write_geometry

    vertices = np.asarray(vertices, dtype=np.float32)
    faces = np.asarray(faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError(f"surfaces: need (N, 3) vertices and (M, 3) faces, not {vertices.shape} and {faces.shape}")
    # write_geometry takes a file name only.
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder, "surface")
        write_geometry(str(path), vertices, faces.astype(np.int32))
        return path.read_bytes()


def surface_source(value: object) -> LayerSource:
    """A surface: URL, path, bytes, or a (vertices, faces) pair as nibabel's read_geometry gives."""
    common = _common("surfaces", value)
    if common:
        return common
    if isinstance(value, tuple) and len(value) >= 2 and all(isinstance(v, np.ndarray) for v in value[:2]):
        return LayerSource("surfaces", data=freesurfer_surface_bytes(value[0], value[1]), name="mesh")
    raise TypeError(f"surfaces: cannot show a {type(value).__name__} (give a path, URL, bytes or (vertices, faces))")


def overlay_source(value: object) -> LayerSource:
    """Per-vertex values: URL, path, bytes, or a 1-D array (written as a FreeSurfer curv file)."""
    common = _common("overlays", value)
    if common:
        return common
    if isinstance(value, np.ndarray) and value.ndim == 1:
        from nibabel.freesurfer import write_morph_data

        out = io.BytesIO()
        write_morph_data(out, value.astype(np.float32))
        return LayerSource("overlays", data=out.getvalue(), name="array")
    raise TypeError(f"overlays: cannot show a {type(value).__name__} (give a path, URL, bytes or a 1-D array)")


def network_source(value: object) -> LayerSource:
    """A network: URL, path, bytes, or a dict in one of the JSON layouts the element reads."""
    common = _common("network", value)
    if common:
        return common
    if isinstance(value, dict):
        return LayerSource("network", data=json.dumps(value).encode("utf-8"), name="dict")
    raise TypeError(f"network: cannot show a {type(value).__name__} (give a path, URL, bytes or a dict)")


_CONVERTERS = {
    "volume": volume_source,
    "tracts": tract_source,
    "surfaces": surface_source,
    "overlays": overlay_source,
    "network": network_source,
}


def layer_sources(kind: LayerKind, value: object) -> list[LayerSource]:
    """Every layer of one kind: None or [] for none, one source, or a list of sources."""
    if value is None:
        return []
    if kind == "tracts" and is_streamlines(value):
        items: list[object] = [value]
    elif kind == "surfaces" and isinstance(value, tuple) and len(value) == 2 and all(isinstance(v, np.ndarray) for v in value):
        items = [value]
    elif kind == "volume" and isinstance(value, tuple) and len(value) == 2 and isinstance(value[0], np.ndarray):
        items = [value]
    elif isinstance(value, (list, tuple)):
        items = list(value)
    else:
        items = [value]
    limit = MAX_SOURCES[kind]
    if limit is not None and len(items) > limit:
        raise ValueError(
            f"{kind}: the element shows at most {limit} source{'s' if limit > 1 else ''} of this kind today, "
            f"not {len(items)} (more come with its layer children)"
        )
    return [_CONVERTERS[kind](item) for item in items]
