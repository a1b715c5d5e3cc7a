"""Serialized FMU states: round trip, and rejection of anything not written by the FMU (no pickle)."""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "fmus" / "common"))
from fmu_support.state_codec import StateFormatError, decode_state, encode_state

STATE = {"model": {"t": 1.5, "T": np.linspace(290, 300, 7), "n": np.int64(3)}, "inputs": {"u": np.zeros(4)}}


def test_round_trip_is_exact() -> None:
    back = decode_state(encode_state(STATE, "M"), "M")
    assert back["model"]["t"] == 1.5 and np.array_equal(back["model"]["T"], STATE["model"]["T"])
    assert np.array_equal(back["inputs"]["u"], np.zeros(4))


def test_round_trip_keeps_shapes_dtypes_and_layout_and_is_deterministic() -> None:
    F = np.asfortranarray(np.arange(12.0).reshape(3, 4))
    state = {"s": 2.5, "n": np.int64(-3), "b": True, "F": F, "e": np.zeros((0, 3)), "u8": np.arange(5, dtype=np.uint8)}
    blob = encode_state(state, "M")
    assert blob == encode_state(state, "M")  # equal states give equal bytes
    back = decode_state(blob, "M")
    for k, v in state.items():
        v = np.asarray(v)
        assert np.shape(back[k]) == v.shape and np.asarray(back[k]).dtype == v.dtype, k
        assert np.array_equal(back[k], v), k
    assert np.ndim(back["s"]) == 0 and float(back["s"]) == 2.5  # a scalar stays a scalar
    assert back["F"].flags.writeable


@pytest.mark.parametrize(
    "blob, match",
    [
        (b"short", "too short"),
        (pickle.dumps(STATE) * 2, "no thermoflutter header"),
    ],
)
def test_foreign_bytes_are_rejected(blob: bytes, match: str) -> None:
    with pytest.raises(StateFormatError, match=match):
        decode_state(blob, "M")


def test_tampered_payload_and_wrong_model_are_rejected() -> None:
    blob = bytearray(encode_state(STATE, "M"))
    blob[-10] ^= 0xFF
    with pytest.raises(StateFormatError, match="checksum"):
        decode_state(bytes(blob), "M")
    with pytest.raises(StateFormatError, match="belongs to model 'M'"):
        decode_state(encode_state(STATE, "M"), "Other")


def test_objects_cannot_be_encoded() -> None:
    with pytest.raises(TypeError, match="unsupported type"):
        encode_state({"x": object()}, "M")
