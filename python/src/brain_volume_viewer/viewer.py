"""`Viewer`: the `<brain-volume-viewer>` element as a notebook widget."""

from __future__ import annotations

import asyncio
import difflib
import threading
import uuid
from pathlib import Path
from typing import Any, Callable, Optional, Union

import anywidget
import traitlets
from ipywidgets import CallbackDispatcher, Layout

from .attributes import DATA_ATTRIBUTES, element_traits, property_names, static_text
from .sources import LayerKind, layer_sources

#: The layers, by the name of their data argument (and property) here.
LAYER_KINDS: tuple[LayerKind, ...] = ("volume", "tracts", "surfaces", "overlays", "network")
#: Default height of the widget when `layout` gives none (the element's own default).
DEFAULT_HEIGHT = "480px"
#: How long snapshot() waits for the front end's answer by default, in seconds.
SNAPSHOT_TIMEOUT_S = 60.0

_OWN_NAMES = {"snapshot", "snapshot_async", "save_png", "save_png_async", "on", "on_load", "on_error", "on_pick", *LAYER_KINDS}

EventCallback = Callable[[dict[str, Any]], Any]


class SnapshotPending(RuntimeError):
    """The front end has not yet sent the picture of the viewer's latest state (see `Viewer.snapshot`)."""


def _widget_js() -> Path:
    static_text("widget.js")  # a clear error when `npm run build` has not written it
    return Path(__file__).with_name("static") / "widget.js"


_ElementAttributes = type(
    "_ElementAttributes",
    (traitlets.HasTraits,),
    element_traits(reserved=set(dir(anywidget.AnyWidget)) | _OWN_NAMES),
)


class Viewer(_ElementAttributes, anywidget.AnyWidget):  # type: ignore[misc, valid-type]
    """A brain MRI volume by GPU ray casting, with tracts, surfaces and a network, in a notebook.

    Data arguments (each also a property: `viewer.tracts = ...`) take a URL (``http(s)://`` or
    `Url(...)`, fetched by the browser), a local path, the bytes of a file, or in-memory data:
    `volume` a nibabel image (Nifti1/2, MGH, or any spatial image), a numpy array or
    ``(array, affine)``; `tracts` a nibabel Tractogram / TrkFile / TckFile or a list of (N, 3)
    arrays in RAS+ mm; `surfaces` ``(vertices, faces)``; `overlays` 1-D arrays; `network` a dict.
    Tracts, surfaces and overlays also take a list of such sources.

    Every other attribute of the element is a synced trait named in snake_case
    (`opacity`, `steps`, `min_tract_length`, `tract_color`, `window`, `azimuth`, ...): set it here
    and the picture changes; move a control in the widget and the trait follows. Size the widget
    with `layout` (``layout={"width": "640px", "height": "480px"}``).
    """

    _esm = _widget_js()

    _properties = traitlets.Dict(property_names()).tag(sync=True)
    _volume = traitlets.List(traitlets.Dict()).tag(sync=True)
    _tracts = traitlets.List(traitlets.Dict()).tag(sync=True)
    _surfaces = traitlets.List(traitlets.Dict()).tag(sync=True)
    _overlays = traitlets.List(traitlets.Dict()).tag(sync=True)
    _network = traitlets.List(traitlets.Dict()).tag(sync=True)
    #: Element events the front end forwards (those with a Python callback).
    _events = traitlets.List(traitlets.Unicode()).tag(sync=True)
    #: Names this widget to its front-end views (anywidget gives each view its own proxy of the model).
    _viewer_id = traitlets.Unicode().tag(sync=True)
    #: Bumped on every change of the picture's inputs; the front end tags the frames it sends with it.
    _state_version = traitlets.Int(0).tag(sync=True)

    def __init__(
        self,
        volume: object = None,
        tracts: object = None,
        surfaces: object = None,
        overlays: object = None,
        network: object = None,
        **attributes: Any,
    ) -> None:
        self._check_names(attributes)
        # The element fills the widget: without a height the widget would collapse to nothing.
        layout = attributes.pop("layout", None)
        if layout is None:
            layout = {"height": DEFAULT_HEIGHT}
        elif isinstance(layout, dict) and not layout.get("height"):
            layout = {**layout, "height": DEFAULT_HEIGHT}
        elif isinstance(layout, Layout) and not layout.height:
            layout.height = DEFAULT_HEIGHT
        self._sources: dict[str, object] = {}
        self._serial = 0
        self._callbacks: dict[str, CallbackDispatcher] = {}
        self._latest_frame: Optional[tuple[int, bytes]] = None
        self._pending: dict[str, Callable[[Optional[bytes], Optional[str]], None]] = {}
        data: dict[LayerKind, object] = {"volume": volume, "tracts": tracts, "surfaces": surfaces, "overlays": overlays, "network": network}
        # The layers go into the state the widget opens with: one message, with the bytes as buffers.
        layer_state = {f"_{kind}": self._layer_state(kind, value) for kind, value in data.items()}
        super().__init__(layout=layout, _viewer_id=uuid.uuid4().hex, **layer_state, **attributes)
        self._sources.update({k: v for k, v in data.items() if v is not None})
        self.on_msg(self._on_front_end_message)
        picture_inputs = [*property_names(), *(f"_{kind}" for kind in LAYER_KINDS)]
        self.observe(self._bump_version, names=picture_inputs)

    def _check_names(self, attributes: dict[str, Any]) -> None:
        allowed = set(self.class_trait_names())
        for name in attributes:
            if name in allowed and not name.startswith("_"):
                continue
            hint = ""
            if name.replace("_", "-") in DATA_ATTRIBUTES:
                hint = f" ({name!r} is the data argument {DATA_ATTRIBUTES[name.replace('_', '-')]!r})"
            else:
                close = difflib.get_close_matches(name, sorted(property_names()), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise TypeError(f"Viewer() got an unexpected keyword argument {name!r}{hint}")

    # --- data layers -----------------------------------------------------------------------------

    def _layer_state(self, kind: LayerKind, value: object) -> list[dict[str, Any]]:
        states = []
        for source in layer_sources(kind, value):
            self._serial += 1
            # The serial makes setting the same source again a change (the element retries a URL then).
            states.append({**source.to_state(), "serial": self._serial})
        return states

    def _set_layer(self, kind: LayerKind, value: object) -> None:
        state = self._layer_state(kind, value)
        setattr(self, f"_{kind}", state)
        if value is None:
            self._sources.pop(kind, None)
        else:
            self._sources[kind] = value

    @property
    def volume(self) -> object:
        """The volume as given (path, URL, bytes, nibabel image, array); None for none."""
        return self._sources.get("volume")

    @volume.setter
    def volume(self, value: object) -> None:
        self._set_layer("volume", value)

    @property
    def tracts(self) -> object:
        """The tracts as given: one source or a list of them."""
        return self._sources.get("tracts")

    @tracts.setter
    def tracts(self, value: object) -> None:
        self._set_layer("tracts", value)

    @property
    def surfaces(self) -> object:
        """The FreeSurfer surfaces as given: one source or a list of them."""
        return self._sources.get("surfaces")

    @surfaces.setter
    def surfaces(self, value: object) -> None:
        self._set_layer("surfaces", value)

    @property
    def overlays(self) -> object:
        """Per-vertex overlays, one per surface, as given."""
        return self._sources.get("overlays")

    @overlays.setter
    def overlays(self, value: object) -> None:
        self._set_layer("overlays", value)

    @property
    def network(self) -> object:
        """The connectome network as given (one JSON source, or the paper's nodes and edges pair)."""
        return self._sources.get("network")

    @network.setter
    def network(self, value: object) -> None:
        self._set_layer("network", value)

    def _bump_version(self, _change: dict[str, Any]) -> None:
        self._state_version += 1

    # --- events ----------------------------------------------------------------------------------

    def on(self, event: str, callback: EventCallback, remove: bool = False) -> EventCallback:
        """Calls `callback(detail)` for each `event` the element fires (any name, e.g. "slice-change")."""
        dispatcher = self._callbacks.setdefault(event, CallbackDispatcher())
        dispatcher.register_callback(callback, remove=remove)
        self._events = sorted(name for name, d in self._callbacks.items() if d.callbacks)
        return callback

    def on_load(self, callback: EventCallback, remove: bool = False) -> EventCallback:
        """`load` events: ``{"layer", "url"}`` once a layer is parsed and on the GPU."""
        return self.on("load", callback, remove)

    def on_error(self, callback: EventCallback, remove: bool = False) -> EventCallback:
        """`error` events: ``{"layer", "url", "code", "message"}``; the previous scene stays."""
        return self.on("error", callback, remove)

    def on_pick(self, callback: EventCallback, remove: bool = False) -> EventCallback:
        """`pick` events (a click on the viewer), with the element's detail: layer, rasMm, voxel, value, ..."""
        return self.on("pick", callback, remove)

    def _on_front_end_message(self, _widget: object, content: dict[str, Any], buffers: list[Any]) -> None:
        kind = content.get("type")
        if kind == "event":
            dispatcher = self._callbacks.get(str(content.get("name")))
            if dispatcher is not None:
                dispatcher(content.get("detail") or {})
        elif kind == "frame" and buffers:
            self._latest_frame = (int(content.get("version", -1)), bytes(buffers[0]))
        elif kind == "snapshot":
            answer = self._pending.pop(str(content.get("id")), None)
            if answer is not None:
                answer(bytes(buffers[0]) if content.get("ok") and buffers else None, content.get("message"))

    # --- snapshots -------------------------------------------------------------------------------

    def _fresh_frame(self) -> Optional[bytes]:
        frame = self._latest_frame
        return frame[1] if frame is not None and frame[0] == self._state_version else None

    def _check_front_end(self) -> None:
        import comm

        if self.comm is None or isinstance(self.comm, comm.DummyComm) or not getattr(self.comm, "kernel", True):
            raise RuntimeError("snapshot: no notebook front end is connected (the picture is drawn by the browser)")

    def snapshot(self, timeout: float = SNAPSHOT_TIMEOUT_S) -> bytes:
        """PNG bytes of the current picture, as the displayed widget drew it.

        The front end sends the widget's picture after each finished frame. When that picture shows
        the current state (no change made since, from Python or the controls), it is returned at
        once. A notebook kernel reads front-end messages only between cells, so right after a change
        in the same cell it cannot have arrived: then this raises `SnapshotPending`; use
        ``await viewer.snapshot_async()`` in that cell, or call `snapshot()` in the next one. From a
        thread other than the kernel's, it asks the front end and waits up to `timeout` seconds.
        """
        fresh = self._fresh_frame()
        if fresh is not None:
            return fresh
        self._check_front_end()
        if _on_event_loop_thread():
            raise SnapshotPending(
                "snapshot: the picture of the latest changes has not come back from the browser yet "
                "(the kernel receives it after this cell). In this cell use `png = await viewer.snapshot_async()`, "
                "or call viewer.snapshot() in the next cell. The widget must be displayed and in view."
            )
        done = threading.Event()
        result: dict[str, Any] = {}

        def answer(png: Optional[bytes], message: Optional[str]) -> None:
            result.update(png=png, message=message)
            done.set()

        request = self._request(answer)
        if not done.wait(timeout):
            self._pending.pop(request, None)
            raise TimeoutError(_timeout_message(timeout))
        return _png_or_raise(result.get("png"), result.get("message"))

    async def snapshot_async(self, timeout: float = SNAPSHOT_TIMEOUT_S) -> bytes:
        """PNG bytes of the current picture: ``png = await viewer.snapshot_async()``, also in the cell that changed it.

        Asks the front end, which answers once every change made before the call is drawn. Works
        where the kernel handles widget messages while a cell awaits (ipykernel 7; tested with
        7.4). Raises TimeoutError after `timeout` seconds (not displayed, scrolled out of view, an
        older kernel) and RuntimeError when the front end cannot draw.
        """
        self._check_front_end()
        loop = asyncio.get_running_loop()
        future: asyncio.Future[bytes] = loop.create_future()

        def settle(png: Optional[bytes], message: Optional[str]) -> None:
            if future.done():
                return
            try:
                future.set_result(_png_or_raise(png, message))
            except RuntimeError as error:
                future.set_exception(error)

        def answer(png: Optional[bytes], message: Optional[str]) -> None:
            loop.call_soon_threadsafe(settle, png, message)

        request = self._request(answer)
        try:
            return await asyncio.wait_for(future, timeout)
        except asyncio.TimeoutError:
            raise TimeoutError(_timeout_message(timeout)) from None
        finally:
            self._pending.pop(request, None)

    def _request(self, answer: Callable[[Optional[bytes], Optional[str]], None]) -> str:
        request = uuid.uuid4().hex
        self._pending[request] = answer
        self.send({"type": "snapshot", "id": request})
        return request

    def save_png(self, path: Union[str, Path], timeout: float = SNAPSHOT_TIMEOUT_S) -> Path:
        """Writes `snapshot()` to `path` (same limits: see `snapshot`) and returns the path."""
        target = Path(path)
        target.write_bytes(self.snapshot(timeout))
        return target

    async def save_png_async(self, path: Union[str, Path], timeout: float = SNAPSHOT_TIMEOUT_S) -> Path:
        """Writes ``await snapshot_async()`` to `path` and returns the path."""
        target = Path(path)
        target.write_bytes(await self.snapshot_async(timeout))
        return target


def _on_event_loop_thread() -> bool:
    """True on a thread whose asyncio loop is running: a notebook cell runs on the kernel's loop, which
    cannot read the front end's answer while the cell blocks."""
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return False
    return True


def _timeout_message(timeout: float) -> str:
    return (
        f"snapshot: no picture from the front end within {timeout:g} s. The widget must be displayed, in view "
        "(a viewer scrolled out of sight draws nothing) and its kernel must handle widget messages while the "
        "cell waits (ipykernel 7)."
    )


def _png_or_raise(png: Optional[bytes], message: Optional[str]) -> bytes:
    if png is None:
        raise RuntimeError(f"snapshot: the front end could not draw: {message or 'no reason given'}")
    return png
