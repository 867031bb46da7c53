"""Each kind of data a Viewer takes becomes the bytes of a file that reads back the same with nibabel."""

from __future__ import annotations

import gzip
import io
import json
from pathlib import Path

import nibabel as nib
import numpy as np
import pytest
from nibabel.streamlines import ArraySequence, TckFile, Tractogram, TrkFile

from brain_volume_viewer.sources import (
    MAX_SOURCES,
    Url,
    is_url,
    layer_sources,
    network_source,
    overlay_source,
    surface_source,
    tract_source,
    volume_source,
)


def load_tracts(data: bytes):
    return nib.streamlines.load(io.BytesIO(data))


def test_urls_pass_through_and_other_strings_are_paths(tmp_path: Path) -> None:
    assert volume_source("https://example.org/t1.nii.gz").url == "https://example.org/t1.nii.gz"
    assert tract_source("HTTP://example.org/a.trk").url == "HTTP://example.org/a.trk"
    assert volume_source(Url("/files/t1.nii.gz")).url == "/files/t1.nii.gz"
    assert volume_source(Url("/files/t1.nii.gz")).to_state() == {"url": "/files/t1.nii.gz"}
    assert not is_url("/files/t1.nii.gz") and not is_url(tmp_path)
    with pytest.raises(FileNotFoundError, match="Url"):
        volume_source(str(tmp_path / "missing.nii.gz"))


def test_a_path_sends_the_file_bytes_unchanged(demo: Path) -> None:
    path = demo / "mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz"
    source = volume_source(path)
    assert source.data == path.read_bytes() and source.name == path.name
    assert volume_source(str(path)).data == source.data
    state = source.to_state()
    assert isinstance(state["bytes"], bytes) and "url" not in state


def test_bytes_are_sent_as_given() -> None:
    assert volume_source(b"abc").data == b"abc"
    assert volume_source(bytearray(b"abc")).data == b"abc"
    assert volume_source(memoryview(b"abc")).data == b"abc"


def test_nifti_image_round_trip() -> None:
    data = np.arange(4 * 5 * 6, dtype=np.int16).reshape(4, 5, 6)
    affine = np.diag([2.0, 3.0, 4.0, 1.0])
    affine[:3, 3] = [-10, 20, 5]
    source = volume_source(nib.Nifti1Image(data, affine))
    back = nib.Nifti1Image.from_bytes(source.data)
    np.testing.assert_array_equal(np.asanyarray(back.dataobj), data)
    np.testing.assert_allclose(back.affine, affine)


def test_nifti2_and_mgh_images_round_trip() -> None:
    data = np.random.default_rng(1).random((6, 5, 4)).astype(np.float32)
    affine = np.diag([1.5, 1.5, 2.0, 1.0])
    back2 = nib.Nifti2Image.from_bytes(volume_source(nib.Nifti2Image(data, affine)).data)
    np.testing.assert_array_equal(back2.get_fdata(), data)
    mgh = volume_source(nib.MGHImage(data, affine))
    back = nib.MGHImage.from_bytes(mgh.data)
    np.testing.assert_array_equal(np.asanyarray(back.dataobj), data)
    np.testing.assert_allclose(back.affine, affine)


def test_a_real_mgz_loaded_with_nibabel_round_trips(shared: Path) -> None:
    image = nib.load(shared / "volumes" / "nibabel_test.mgz")
    back = nib.MGHImage.from_bytes(volume_source(image).data)
    np.testing.assert_array_equal(np.asanyarray(back.dataobj), np.asanyarray(image.dataobj))
    np.testing.assert_allclose(back.affine, image.affine)


def test_other_spatial_images_become_nifti() -> None:
    data = np.ones((3, 4, 5), dtype=np.uint8)
    pair = nib.Nifti1Pair(data, np.eye(4))
    back = nib.Nifti1Image.from_bytes(volume_source(pair).data)
    np.testing.assert_array_equal(np.asanyarray(back.dataobj), data)


@pytest.mark.parametrize(
    ("dtype", "expected"),
    [(np.bool_, np.uint8), (np.float16, np.float32), (np.int64, np.int32), (np.float64, np.float64), (np.uint8, np.uint8)],
)
def test_numpy_arrays_become_nifti_of_a_type_the_element_reads(dtype, expected) -> None:
    data = (np.arange(2 * 3 * 4) % 2).reshape(2, 3, 4).astype(dtype)
    affine = np.diag([0.5, 0.5, 0.5, 1.0])
    back = nib.Nifti1Image.from_bytes(volume_source((data, affine)).data)
    assert back.get_data_dtype() == np.dtype(expected)
    np.testing.assert_array_equal(np.asanyarray(back.dataobj), data.astype(expected))
    np.testing.assert_allclose(back.affine, affine)
    # A bare array: 1 mm voxels at the origin.
    np.testing.assert_allclose(nib.Nifti1Image.from_bytes(volume_source(data).data).affine, np.eye(4))


def test_huge_int64_values_become_float64() -> None:
    data = np.full((2, 2, 2), 2**40, dtype=np.int64)
    back = nib.Nifti1Image.from_bytes(volume_source(data).data)
    assert back.get_data_dtype() == np.float64 and back.get_fdata()[0, 0, 0] == 2**40


def test_bad_volumes_are_refused() -> None:
    with pytest.raises(ValueError, match="3 or 4 dimensions"):
        volume_source(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="4x4"):
        volume_source((np.zeros((2, 2, 2)), np.eye(3)))
    with pytest.raises(TypeError, match="dtype complex"):
        volume_source(np.zeros((2, 2, 2), dtype=complex))
    with pytest.raises(TypeError, match="cannot show a int"):
        volume_source(3)


def streamlines() -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    return [rng.normal(size=(n, 3)).astype(np.float32) * 20 for n in (2, 5, 17)]


def assert_same_streamlines(a, b) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, atol=1e-4)


def test_a_list_of_arrays_becomes_one_tck_in_ras_mm() -> None:
    lines = streamlines()
    source = tract_source(lines)
    assert source.data[:10] == b"mrtrix tra"
    assert_same_streamlines(load_tracts(source.data).streamlines, lines)
    assert_same_streamlines(load_tracts(tract_source(ArraySequence(lines)).data).streamlines, lines)


def test_a_tractogram_is_written_in_ras_mm() -> None:
    lines = streamlines()
    shift = np.eye(4)
    shift[:3, 3] = [1, 2, 3]
    # Streamlines in voxel space with an affine to RAS+ mm: the file holds them in RAS+ mm.
    tractogram = Tractogram(lines, affine_to_rasmm=shift)
    back = load_tracts(tract_source(tractogram).data).streamlines
    assert_same_streamlines(back, [s + [1, 2, 3] for s in lines])


def test_trk_and_tck_files_keep_their_format(shared: Path) -> None:
    trk = nib.streamlines.load(shared / "tracts" / "nibabel_standard.trk")
    data = tract_source(trk).data
    assert data[:5] == b"TRACK"
    back = load_tracts(data)
    assert isinstance(back, TrkFile)
    assert_same_streamlines(back.streamlines, trk.streamlines)
    np.testing.assert_allclose(back.header["voxel_to_rasmm"], trk.header["voxel_to_rasmm"])
    tck = nib.streamlines.load(shared / "tracts" / "nibabel_standard.tck")
    back_tck = load_tracts(tract_source(tck).data)
    assert isinstance(back_tck, TckFile)
    assert_same_streamlines(back_tck.streamlines, tck.streamlines)


def test_streamlines_versus_a_list_of_layers(demo: Path) -> None:
    lines = streamlines()
    assert len(layer_sources("tracts", lines)) == 1  # (N, 3) arrays: one tractogram
    assert len(layer_sources("tracts", [lines, lines])) == 2  # two lists of arrays: two layers
    path = demo / "synthetic_10k.trk"
    assert [s.name for s in layer_sources("tracts", [path, lines])] == ["synthetic_10k.trk", "streamlines"]
    assert layer_sources("tracts", None) == [] and layer_sources("tracts", []) == []


def test_surfaces_and_overlays_round_trip(tmp_path: Path) -> None:
    vertices = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 10]], dtype=np.float32)
    faces = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
    path = tmp_path / "lh.test"
    path.write_bytes(surface_source((vertices, faces)).data)
    coords, back_faces = nib.freesurfer.read_geometry(str(path))
    np.testing.assert_allclose(coords, vertices)
    np.testing.assert_array_equal(back_faces, faces)
    # A (vertices, faces) pair is one surface, not two sources.
    assert len(layer_sources("surfaces", (vertices, faces))) == 1
    values = np.linspace(-1, 1, 4).astype(np.float32)
    curv = tmp_path / "lh.curv"
    curv.write_bytes(overlay_source(values).data)
    np.testing.assert_allclose(nib.freesurfer.read_morph_data(str(curv)), values)


def test_a_real_surface_path_is_sent_as_is(shared: Path) -> None:
    path = shared / "surfaces" / "lh.pial"
    assert surface_source(path).data == path.read_bytes()


def test_a_network_dict_becomes_json() -> None:
    network = {"nodes": [{"name": "a", "x": 0, "y": 0, "z": 0}], "edges": []}
    assert json.loads(network_source(network).data) == network


def test_limits_per_kind() -> None:
    assert MAX_SOURCES["volume"] == 1
    with pytest.raises(ValueError, match="at most 1 source"):
        layer_sources("volume", [b"a", b"b"])
    assert len(layer_sources("network", [b"{}", b"{}"])) == 2  # the paper's nodes.json + edges.json


def test_gzipped_bytes_stay_gzipped(demo: Path) -> None:
    data = (demo / "mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz").read_bytes()
    assert volume_source(data).data[:2] == b"\x1f\x8b"
    image = nib.Nifti1Image.from_bytes(gzip.decompress(volume_source(data).data))
    assert image.shape == nib.load(demo / "mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz").shape
