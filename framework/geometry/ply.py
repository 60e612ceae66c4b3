"""A strict reader of PLY point clouds (the vertex element: x, y, z and optional normals).

Open3D's reader returns uninitialised memory when a value does not parse (an ASCII
``inf``) and trusts the header's vertex count, so a truncated or corrupt header makes it
allocate whatever the count says (petabytes) and die. This reader checks the header
first: known format, bounded header, the vertex count against the bytes the file holds
(binary) or the lines it has (ASCII), before allocating anything; every fault is a
:class:`~mantra.errors.CloudFileError` naming the file and the problem.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mantra.errors import CloudFileError

#: PLY scalar types and their numpy codes
_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
          "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
          "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
          "float64": "f8"}
_MAX_HEADER = 1 << 16  # bytes; real headers are a few hundred


def read_ply(path: str | Path) -> tuple[np.ndarray, np.ndarray | None]:
    """Points ``(N, 3)`` and normals ``(N, 3)`` (or None) of a PLY file's vertex element.

    Raises
    ------
    CloudFileError
        Not a PLY file, truncated or malformed header, a vertex count the file cannot
        hold, values that do not parse, no x/y/z properties.
    """
    p = Path(path)
    name = str(p)
    raw = p.read_bytes()
    if not raw.startswith(b"ply"):
        raise CloudFileError(f"{name!r} is not a PLY file (it does not start with 'ply')")
    end = raw.find(b"end_header", 0, _MAX_HEADER)
    if end < 0:
        raise CloudFileError(
            f"{name!r}: the PLY header has no 'end_header' within its first "
            f"{_MAX_HEADER} bytes (a truncated or corrupt file); re-export the cloud")
    nl = raw.find(b"\n", end)
    body_start = len(raw) if nl < 0 else nl + 1
    try:
        header = raw[:end].decode("ascii").splitlines()
    except UnicodeDecodeError:
        raise CloudFileError(f"{name!r}: the PLY header is not ASCII text") from None
    fmt = None
    elements: list[tuple[str, int, list[tuple[str, str]]]] = []
    for ln in header[1:]:
        tok = ln.split()
        if not tok or tok[0] in ("comment", "obj_info"):
            continue
        if tok[0] == "format" and len(tok) == 3:
            fmt = tok[1]
        elif tok[0] == "element" and len(tok) == 3:
            try:
                count = int(tok[2])
            except ValueError:
                raise CloudFileError(f"{name!r}: bad PLY element line {ln!r}") from None
            if count < 0:
                raise CloudFileError(f"{name!r}: negative element count in {ln!r}")
            elements.append((tok[1], count, []))
        elif tok[0] == "property" and elements:
            if tok[1] == "list":
                elements[-1][2].append(("list", tok[-1]))
            elif len(tok) == 3 and tok[1] in _TYPES:
                elements[-1][2].append((tok[2], _TYPES[tok[1]]))
            else:
                raise CloudFileError(f"{name!r}: unsupported PLY property line {ln!r}")
        else:
            raise CloudFileError(f"{name!r}: unexpected PLY header line {ln!r}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise CloudFileError(f"{name!r}: unknown PLY format {fmt!r}; allowed: ascii, "
                             "binary_little_endian, binary_big_endian")
    if not elements or elements[0][0] != "vertex":
        raise CloudFileError(f"{name!r}: the first PLY element must be 'vertex'; got "
                             f"{[e[0] for e in elements]}")
    _, n, props = elements[0]
    names = [pn for pn, _ in props]
    if any(t == "list" for _, t in props):
        raise CloudFileError(f"{name!r}: list properties in the vertex element are not "
                             "supported")
    for c in ("x", "y", "z"):
        if c not in names:
            raise CloudFileError(f"{name!r}: the vertex element has no {c!r} property "
                                 f"(properties: {names})")
    body = raw[body_start:]
    if fmt == "ascii":
        lines = body.split(b"\n", n)[:n]
        if len(lines) < n or (n and not lines[-1].strip()):
            raise CloudFileError(f"{name!r}: the header announces {n} vertices but the "
                                 f"file holds fewer (truncated); re-export the cloud")
        try:
            data = np.array([[float(v) for v in ln.split()[:len(props)]] for ln in lines],
                            dtype=np.float64).reshape(n, -1)
        except ValueError as exc:
            raise CloudFileError(f"{name!r}: a vertex value does not parse ({exc})") from None
        if data.shape[1] != len(props):
            raise CloudFileError(f"{name!r}: vertex lines have {data.shape[1]} values; the "
                                 f"header declares {len(props)} properties")
        cols = {pn: data[:, i] for i, pn in enumerate(names)}
    else:
        order = "<" if fmt == "binary_little_endian" else ">"
        dt = np.dtype([(pn, order + t) for pn, t in props])
        if n * dt.itemsize > len(body):
            raise CloudFileError(
                f"{name!r}: the header announces {n} vertices ({n * dt.itemsize} bytes) "
                f"but the file holds {len(body)} bytes after the header (truncated or "
                "corrupt); re-export the cloud")
        rec = np.frombuffer(body, dtype=dt, count=n)
        cols = {pn: rec[pn].astype(np.float64) for pn in names}
    pts = np.stack([cols["x"], cols["y"], cols["z"]], axis=1)
    nrm = None
    if all(c in cols for c in ("nx", "ny", "nz")):
        nrm = np.stack([cols["nx"], cols["ny"], cols["nz"]], axis=1)
    return pts, nrm
