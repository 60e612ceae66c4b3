"""Static export of a viser scene: a page that opens from ``file://`` with no server.

viser 1.1.1 ships its client as one ``index.html`` whose only script carries the whole
app (zstd-compressed, base-88 text in ``data-*`` attributes); the client plays a scene
recording given as base64 in ``window.__VISER_EMBED_DATA__`` (``StateSerializer.as_html``).
:func:`write_page` writes that page; with a shared client it moves the app script into
one ``.js`` file loaded by a relative ``<script src>``, which a ``file://`` page may do
(unlike ``fetch``), so many pages share one copy of the client.
"""

from __future__ import annotations

import base64
import json
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from mantra.errors import BackendError

_APP_SCRIPT = re.compile(
    r'<script data-p="(?P<p>[^"]*)" data-ss="(?P<ss>\d+)" data-cs="(?P<cs>\d+)">'
    r"(?P<body>.*?)</script>", re.S)
_DATASET = "const d=document.currentScript.dataset;"


def _client_html() -> str:
    import viser

    p = Path(viser.__file__).parent / "client" / "build" / "index.html"
    if not p.is_file():
        raise BackendError(f"viser's pre-built client {p} is missing; reinstall viser==1.1.1")
    return p.read_text()


def serialized_scene(server: Any, steps: Sequence[tuple[str, Callable[[], None]]] = (),
                     step_s: float = 0.0) -> bytes:
    """viser's recording of the scene: the current state, then each step's changes
    ``step_s`` seconds apart (a static scene without steps)."""
    # as_html() clears stale recordings the same way before serializing
    server._websock_server._record_handles.clear()
    ser = server.get_scene_serializer()
    for _label, apply in steps:
        apply()
        ser.insert_sleep(step_s)
    data = ser.serialize()
    if steps:
        steps[0][1]()  # the live scene goes back to the first step
    return bytes(data)


def client_script() -> str:
    """viser's client app as a stand-alone classic script (its data inlined)."""
    m = _APP_SCRIPT.search(_client_html())
    if m is None or _DATASET not in m.group("body"):
        raise BackendError("this viser client build has an unexpected layout; the shared "
                           "client export supports viser==1.1.1")
    data = json.dumps({"p": m.group("p"), "ss": m.group("ss"), "cs": m.group("cs")})
    return m.group("body").replace(_DATASET, f"const d={data};", 1)


def write_page(server: Any, path: str | Path, shared_client: str | Path | None = None, *,
               steps: Sequence[tuple[str, Callable[[], None]]] = (), step_s: float = 0.0
               ) -> Path:
    """Write the scene of ``server`` to ``path`` (see :meth:`Scene.export_html`)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    html = _client_html()
    data = base64.b64encode(serialized_scene(server, steps, step_s)).decode("ascii")
    inject = (f'<script>window.__VISER_EMBED_DATA__="{data}";'
              "window.__VISER_EMBED_CONFIG__={darkMode:false};</script>")
    if shared_client is not None:
        js = Path(shared_client)
        if js.parent.resolve() != out.parent.resolve():
            raise BackendError(f"the shared client {js} must be in the page's folder "
                               f"{out.parent}")
        if not js.is_file():
            js.write_text(client_script())
        m = _APP_SCRIPT.search(html)
        assert m is not None  # client_script() checked the layout
        html = html[:m.start()] + html[m.end():]
        inject += f'<script src="{js.name}"></script>'
    head_end = html.index("</head>")
    out.write_text(html[:head_end] + inject + html[head_end:])
    return out
