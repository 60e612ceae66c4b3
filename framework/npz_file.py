"""The one file format of everything mantra saves: numeric arrays in an ``.npz`` archive
plus JSON metadata in its ``__meta__`` member (DESIGN.md, data conventions).

Densities, forward models, transition datasets, grasp models, glove calibrations and
occupancy maps all write through :func:`write_npz` and read through :func:`read_npz`, so a
missing or corrupt file gives the same :class:`~mantra.errors.ModelFileError` whatever
kind it was meant to be. Loading never executes code (``allow_pickle=False``); each
reader then checks its own ``format``/``kind`` and schema version in the metadata.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import ModelFileError, ValidationError

#: the archive member that holds the JSON metadata
META_KEY = "__meta__"


def write_npz(path: Any, arrays: Mapping[str, Any], meta: Mapping[str, Any], *,
              compressed: bool = False) -> Path:
    """Write ``arrays`` and the JSON-serialisable ``meta`` to exactly ``path``.

    Parameters
    ----------
    path : path-like
        Written as given (numpy's own ``savez`` would append ``.npz``).
    arrays : mapping of str to array-like
        Numeric (or byte) arrays; object arrays are refused, as is the name ``__meta__``.
    meta : mapping
        Metadata (format or kind, schema version, parameters ...).
    compressed : bool, default False
        ``np.savez_compressed`` instead of ``np.savez``.
    """
    payload: dict[str, np.ndarray] = {}
    for k, v in arrays.items():
        a = np.ascontiguousarray(v)
        if k == META_KEY or a.dtype == object:
            raise ValidationError(f"cannot save array {k!r}: saved arrays must be numeric and "
                                  f"not named {META_KEY!r}")
        payload[k] = a
    payload[META_KEY] = np.frombuffer(json.dumps(dict(meta)).encode("utf-8"), dtype=np.uint8)
    p = Path(path)
    with open(p, "wb") as fh:
        (np.savez_compressed if compressed else np.savez)(fh, **payload)  # type: ignore[arg-type]
    return p


def read_npz(path: Any, what: str, hint: str = "", *, allow_nan: bool = True
             ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Arrays and metadata of a file written by :func:`write_npz`.

    Parameters
    ----------
    path : path-like
    what : str
        What the file should be (``"grasp model"``), for the error messages.
    hint : str, optional
        How to make a good file, appended to the errors (``"re-create it with ..."``).
    allow_nan : bool, default True
        False: a NaN in any float array is an error (files whose arrays are parameters:
        models; an occupancy map keeps NaN for unobserved cells).

    Raises
    ------
    ModelFileError
        The file does not exist, is not an npz archive with JSON metadata, or its
        metadata is not a JSON object.
    """
    p = Path(path)
    tail = f"; {hint}" if hint else ""
    if not p.is_file():
        raise ModelFileError(f"{what} file {str(p)!r} does not exist{tail}")
    try:
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        meta = json.loads(bytes(arrays.pop(META_KEY).astype(np.uint8)).decode("utf-8"))
    except Exception as exc:  # zip, KeyError, JSON, pickle refused: all "not our file"
        raise ModelFileError(f"{what} file {str(p)!r} is not a mantra {what} file "
                             f"({type(exc).__name__}: {exc}){tail}") from None
    if not isinstance(meta, dict):
        raise ModelFileError(f"{what} file {str(p)!r} has malformed metadata "
                             f"(a JSON {type(meta).__name__}, not an object){tail}")
    for name, a in arrays.items():
        # a model's parameters are never NaN (limits may be infinite); no file of mantra
        # holds complex numbers (numpy would drop their imaginary part without a word)
        if np.iscomplexobj(a) or (not allow_nan and a.dtype.kind == "f" and np.isnan(a).any()):
            bad = "complex values" if np.iscomplexobj(a) else \
                f"{int(np.isnan(a).sum())} NaN value(s)"
            raise ModelFileError(f"{what} file {str(p)!r}: array {name!r} holds {bad}; the "
                                 f"file is damaged or was edited{tail}")
    return arrays, meta
