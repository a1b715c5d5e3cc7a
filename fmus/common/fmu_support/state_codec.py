"""Serialized FMU states: a format that cannot execute code on load.

Layout: ``MAGIC (8 bytes) | version (uint32 LE) | sha256 of payload (32 bytes) | payload``, where the
payload is an uncompressed ``.npz`` archive (as ``numpy.savez`` writes it, readable by ``numpy.load``, with
fixed member timestamps so that equal states give equal bytes). Nested state dictionaries are flattened with
``/`` separated keys. Only floats, ints, bools and numeric numpy arrays are allowed, so a state never goes
through pickle.

Decoding trusts nothing but the format: the checksum only detects damage (anyone can compute a sha256), so
every member is read by hand: stored (not compressed) ``.npy`` members only, a numeric dtype (no object or
structured dtypes: nothing that could need pickle), and a declared shape that matches the member's size
exactly (no memory bomb from a forged header).
"""

from __future__ import annotations

import hashlib
import io
import math
import struct
import zipfile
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


_HEADERS: dict[bytes, tuple[tuple[int, ...], bool, np.dtype]] = {}  # parsed .npy headers (they repeat)


def _npy_header(data: bytes, member: str) -> tuple[tuple[int, ...], bool, np.dtype, int]:
    """(shape, fortran_order, dtype, offset of the data) of an ``.npy`` member, parsed by numpy's own
    (``ast.literal_eval``-based, code-free) header reader; parsed headers are cached by their bytes."""
    major = data[6:7]
    if data[:6] != b"\x93NUMPY" or major not in (b"\x01", b"\x02"):
        raise StateFormatError(f"serialized state member {member!r} is not an .npy array of version 1 or 2")
    offset = (
        10 + int.from_bytes(data[8:10], "little") if major == b"\x01" else 12 + int.from_bytes(data[8:12], "little")
    )
    header = data[:offset]
    hit = _HEADERS.get(header)
    if hit is None:
        f = io.BytesIO(header)
        version = np.lib.format.read_magic(f)
        read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
        shape, fortran, dtype = read(f)
        hit = (tuple(int(n) for n in shape), bool(fortran), dtype)
        if len(_HEADERS) > 1024:
            _HEADERS.clear()
        _HEADERS[header] = hit
    return (*hit, offset)


def _read_npz(payload: bytes) -> dict[str, np.ndarray]:
    """The members of an uncompressed npz archive as numeric arrays, checked as described above."""
    flat: dict[str, np.ndarray] = {}
    with zipfile.ZipFile(io.BytesIO(payload)) as zf:
        for info in zf.infolist():
            if not info.filename.endswith(".npy"):
                raise StateFormatError(f"serialized state member {info.filename!r} is not an .npy array")
            if info.compress_type != zipfile.ZIP_STORED or info.file_size > len(payload):
                raise StateFormatError(f"serialized state member {info.filename!r} is compressed or oversized")
            data = zf.read(info)
            shape, fortran, dtype, offset = _npy_header(data, info.filename)
            name = info.filename[:-4]
            if dtype.hasobject or dtype.kind not in "fiub" or dtype.fields is not None:
                raise StateFormatError(
                    f"serialized state entry {name!r} has dtype {dtype}: only numeric arrays "
                    "are accepted (no objects, no pickle)"
                )
            count = math.prod(shape)
            body = data[offset:]
            if count < 0 or count * dtype.itemsize != len(body):
                raise StateFormatError(
                    f"serialized state entry {name!r} declares shape {shape} but holds {len(body)} bytes"
                )
            arr = np.frombuffer(body, dtype=dtype, count=count)
            arr = arr.reshape(shape[::-1]).T if fortran else arr.reshape(shape)
            flat[name] = arr
    return flat


_ENCODED_HEADERS: dict[tuple[str, tuple[int, ...]], bytes] = {}


def _npy_bytes(arr: np.ndarray) -> bytes:
    """``numpy.save`` of a numeric array (C order, format 1.0) without its per-call overhead."""
    key = (arr.dtype.str, arr.shape)
    head = _ENCODED_HEADERS.get(key)
    if head is None:
        f = io.BytesIO()
        np.lib.format.write_array_header_1_0(
            f, {"descr": np.lib.format.dtype_to_descr(arr.dtype), "fortran_order": False, "shape": arr.shape}
        )
        head = f.getvalue()
        if len(_ENCODED_HEADERS) > 1024:
            _ENCODED_HEADERS.clear()
        _ENCODED_HEADERS[key] = head
    return head + arr.tobytes(order="C")  # shape () stays (): a scalar is not a 1-vector


def encode_state(state: dict[str, Any], model_id: str) -> bytes:
    """Serialize a (nested) state dictionary; ``model_id`` is checked again on decode."""
    flat = _flatten(state)
    flat["__model_id__"] = np.frombuffer(model_id.encode(), dtype=np.uint8)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_STORED) as zf:
        for name, arr in flat.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))  # same state, same bytes
            zf.writestr(info, _npy_bytes(arr))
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
    payload = blob[_HEADER.size :]
    if hashlib.sha256(payload).digest() != digest:
        raise StateFormatError("serialized state checksum mismatch (damaged or altered)")
    try:
        flat = _read_npz(payload)
    except StateFormatError:
        raise
    except Exception as exc:
        raise StateFormatError(f"serialized state payload unreadable: {exc}") from exc
    stored_id = bytes(flat.pop("__model_id__", np.zeros(0, np.uint8))).decode(errors="replace")
    if stored_id != model_id:
        raise StateFormatError(f"serialized state belongs to model {stored_id!r}, not {model_id!r}")
    return _unflatten(flat)
