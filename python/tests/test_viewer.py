"""The Viewer's Python side: arguments, the state that goes to the front end, events, snapshots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from ipywidgets import Layout
from ipywidgets.widgets.widget import _remove_buffers

from brain_volume_viewer import SnapshotPending, Viewer


def test_unknown_keywords_are_refused_with_a_hint() -> None:
    with pytest.raises(TypeError, match="did you mean 'opacity'"):
        Viewer(opacty=3)
    with pytest.raises(TypeError, match="data argument 'volume'"):
        Viewer(src="t1.nii.gz")
    with pytest.raises(TypeError, match="unexpected keyword argument '_volume'"):
        Viewer(_volume=[])


def test_attributes_as_keywords_and_traits() -> None:
    viewer = Viewer(opacity=3, min_tract_length=20, tract_color="dps:fa", hide_volume=True, crossorigin="anonymous")
    assert (viewer.opacity, viewer.min_tract_length, viewer.tract_color, viewer.hide_volume) == (3.0, 20.0, "dps:fa", True)
    assert viewer.crossorigin == "anonymous"
    viewer.crossorigin = None
    assert viewer.layout.height == "480px"
    assert Viewer(layout={"width": "256px", "height": "192px"}).layout.height == "192px"
    assert Viewer(layout={"width": "256px"}).layout.height == "480px"
    assert Viewer(layout=Layout(width="100%")).layout.height == "480px"


def test_local_data_goes_out_as_binary_buffers_not_json(demo: Path) -> None:
    volume = demo / "mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz"
    viewer = Viewer(volume=volume, tracts="https://example.org/t.trk")
    state, buffer_paths, buffers = _remove_buffers(viewer.get_state())
    assert ["_volume", 0, "bytes"] in buffer_paths
    assert any(bytes(b) == volume.read_bytes() for b in buffers)
    assert "bytes" not in state["_volume"][0] and state["_volume"][0]["name"] == volume.name
    assert state["_tracts"] == [{"url": "https://example.org/t.trk", "serial": state["_tracts"][0]["serial"]}]
    assert viewer.volume == volume and viewer.tracts == "https://example.org/t.trk"


def test_setting_a_layer_again_is_a_change() -> None:
    viewer = Viewer()
    seen = []
    viewer.observe(lambda change: seen.append(change["name"]), names=["_tracts"])
    viewer.tracts = "https://example.org/t.trk"
    viewer.tracts = "https://example.org/t.trk"  # the element retries a URL set again
    viewer.tracts = None
    assert seen == ["_tracts"] * 3 and viewer.tracts is None and viewer._tracts == []


def test_lists_of_layers() -> None:
    lines = [np.zeros((2, 3), dtype=np.float32), np.ones((3, 3), dtype=np.float32)]
    viewer = Viewer(tracts=[lines, "https://example.org/t.trk"])
    assert len(viewer._tracts) == 2 and "bytes" in viewer._tracts[0] and viewer._tracts[1]["url"]
    with pytest.raises(ValueError, match="at most 1"):
        viewer.volume = [b"a", b"b"]


def test_the_state_version_counts_changes_of_the_picture() -> None:
    viewer = Viewer()
    viewer.opacity = 2
    viewer.volume = b"x"
    assert viewer._state_version == 2
    viewer.on_load(lambda detail: None)  # not a change of the picture
    assert viewer._state_version == 2


def test_events_reach_callbacks_by_name() -> None:
    viewer = Viewer()
    loads, picks = [], []
    viewer.on_load(loads.append)
    viewer.on_pick(picks.append)
    assert viewer._events == ["load", "pick"]
    # What ipywidgets calls for a custom message from the front end.
    viewer._handle_custom_msg({"type": "event", "name": "load", "detail": {"layer": "volume", "url": ""}}, [])
    viewer._handle_custom_msg({"type": "event", "name": "pick", "detail": {"point": [1, 2, 3]}}, [])
    viewer._handle_custom_msg({"type": "event", "name": "error", "detail": {}}, [])
    assert loads == [{"layer": "volume", "url": ""}] and picks == [{"point": [1, 2, 3]}]
    viewer.on_pick(picks.append, remove=True)
    assert viewer._events == ["load"]


def test_snapshot_returns_the_pushed_picture_only_while_it_is_current() -> None:
    viewer = Viewer()
    png = b"\x89PNG\r\n\x1a\n..."
    viewer._handle_custom_msg({"type": "frame", "version": viewer._state_version}, [memoryview(png)])
    assert viewer.snapshot() == png
    viewer.opacity = 1  # the pushed picture no longer shows the state
    with pytest.raises(RuntimeError, match="no notebook front end"):
        viewer.snapshot()
    # A picture tagged with another state is never returned either.
    viewer._handle_custom_msg({"type": "frame", "version": viewer._state_version - 1}, [memoryview(png)])
    with pytest.raises(RuntimeError):
        viewer.snapshot()
    assert issubclass(SnapshotPending, RuntimeError)  # documented: `except RuntimeError` catches it
