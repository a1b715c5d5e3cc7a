"""Serialized FMU states: a format that cannot execute code on load.

Layout: ``MAGIC (8 bytes) | version (uint32 LE) | sha256 of payload (32 bytes) | payload``, where the
payload is an uncompressed ``.npz`` archive (``numpy.savez``) read back with ``allow_pickle=False``.
Nested state dictionaries are flattened with ``/`` separated keys. Only floats, ints, bools and numeric
numpy arrays are allowed, so a state never goes through pickle.
"""

from __future__ import annotations

import hashlib
import io
import struct
from typing import Any

import numpy as np

MAGIC = b"TFSTATE\x00"
VERSION = 1
_HEADER = struct.Struct("<8sI32s")


class StateFormatError(ValueError):
    """A serialized state that was not written by a thermoflutter FMU (or was damaged)."""


def _flatten(state: dict[str, Any], prefix: str = "") -> dict[str, np.ndarray]:
    flat: dict[str, np.ndarray] = {}
    for key, value in state.items():
        if "/" in key:
            raise ValueError(f"state key {key!r} must not contain '/'")
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(_flatten(value, name + "/"))
        else:
            arr = np.asarray(value)
            if arr.dtype.kind not in "fiub":
                raise TypeError(f"state entry {name!r} has unsupported type {arr.dtype}")
            flat[name] = arr
    return flat


def _unflatten(flat: dict[str, np.ndarray]) -> dict[str, Any]:
    state: dict[str, Any] = {}
    for name, arr in flat.items():
        parts = name.split("/")
        node = state
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = arr[()] if arr.ndim == 0 else arr.copy()
    return state


def encode_state(state: dict[str, Any], model_id: str) -> bytes:
    """Serialize a (nested) state dictionary; ``model_id`` is checked again on decode."""
    flat = _flatten(state)
    flat["__model_id__"] = np.frombuffer(model_id.encode(), dtype=np.uint8)
    buf = io.BytesIO()
    np.savez(buf, **flat)
    payload = buf.getvalue()
    return _HEADER.pack(MAGIC, VERSION, hashlib.sha256(payload).digest()) + payload


def decode_state(blob: bytes, model_id: str) -> dict[str, Any]:
    """Inverse of :func:`encode_state`; raises :class:`StateFormatError` on anything foreign."""
    blob = bytes(blob)
    if len(blob) < _HEADER.size:
        raise StateFormatError("serialized state too short to hold a thermoflutter header")
    magic, version, digest = _HEADER.unpack_from(blob)
    if magic != MAGIC:
        raise StateFormatError("serialized state has no thermoflutter header (not written by this FMU)")
    if version != VERSION:
        raise StateFormatError(f"serialized state version {version} is not supported (expected {VERSION})")
    payload = blob[_HEADER.size:]
    if hashlib.sha256(payload).digest() != digest:
        raise StateFormatError("serialized state checksum mismatch (damaged or altered)")
    try:
        with np.load(io.BytesIO(payload), allow_pickle=False) as npz:
            flat = {k: npz[k] for k in npz.files}
    except Exception as exc:  # noqa: BLE001 - any parse failure is a format error
        raise StateFormatError(f"serialized state payload unreadable: {exc}") from exc
    stored_id = bytes(flat.pop("__model_id__", np.zeros(0, np.uint8))).decode(errors="replace")
    if stored_id != model_id:
        raise StateFormatError(f"serialized state belongs to model {stored_id!r}, not {model_id!r}")
    return _unflatten(flat)
