"""Untrusted input files: FMU and SSP archives with path-traversal, absolute and symbolic-link members, XML with
entity bombs and external entities (also hidden from a naive text check), and serialized FMU states that were
not written by the FMU. Each is rejected with a clear error, and nothing is written outside the working
folder (the extraction temp folders are redirected into the test's folder and its parent is compared before
and after)."""

from __future__ import annotations

import hashlib
import io
import os
import shutil
import stat
import struct
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim_master.archive import UnsafeArchiveError, UnsafeXMLError, check_xml, safe_extract
from cosim_master.component import StepRejected
from cosim_master.fmpy_component import FmpyComponent, FmuError
from thermoflutter.io.ssp import SSPError, open_ssp, read_ssd, read_ssv

OUTSIDE = "tf_untrusted_escaped.txt"


def _listing(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """A working folder; temp folders (FMU/SSP extraction) go inside it. Yields it and asserts afterwards that
    its parent holds exactly what it held before apart from the working folder itself, that no escaped file
    exists anywhere we can check, and that the temp folder is empty again."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    parent = tmp_path.parent
    before = {p for p in _listing(parent) if not p.startswith(tmp_path.name)}
    yield tmp_path
    after = {p for p in _listing(parent) if not p.startswith(tmp_path.name)}
    assert after == before, f"written outside the working folder: {sorted(after - before)}"
    for place in (Path("/"), Path("/tmp"), parent, tmp_path, Path.cwd()):
        assert not (place / OUTSIDE).exists(), place / OUTSIDE
    assert not any(tmp.iterdir()), f"left behind: {list(tmp.iterdir())}"


def _symlink(name: str, target: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name)
    info.create_system = 3
    info.external_attr = (stat.S_IFLNK | 0o777) << 16
    return info


EVIL_MEMBERS = {
    "dotdot": lambda z: z.writestr("../../../../../../../../" + OUTSIDE, "x"),
    "nested_dotdot": lambda z: z.writestr("resources/../../" + OUTSIDE, "x"),
    "absolute": lambda z: z.writestr("/tmp/" + OUTSIDE, "x"),
    "backslash": lambda z: z.writestr("..\\..\\" + OUTSIDE, "x"),
    "drive": lambda z: z.writestr("C:/" + OUTSIDE, "x"),
    "symlink_dir": lambda z: z.writestr(_symlink("resources/link", "/tmp"), "/tmp"),
    "symlink_file": lambda z: z.writestr(_symlink("binaries/" + OUTSIDE, "../../" + OUTSIDE), "../../" + OUTSIDE),
}
MESSAGES = {"symlink_dir": "symbolic link", "symlink_file": "symbolic link"}


def _evil_copy(src: Path, dst: Path, kind: str) -> Path:
    shutil.copy(src, dst)
    with zipfile.ZipFile(dst, "a") as z:
        EVIL_MEMBERS[kind](z)
    return dst


@pytest.mark.parametrize("kind", sorted(EVIL_MEMBERS))
def test_fmu_archive_with_unsafe_member_is_refused(dist: Path, work: Path, kind: str) -> None:
    evil = _evil_copy(dist / "structure.fmu", work / "evil.fmu", kind)
    expected = MESSAGES.get(kind, "path traversal")
    with pytest.raises(UnsafeArchiveError, match=expected):
        FmpyComponent("evil", evil)  # shared extraction into a temp folder
    with pytest.raises(UnsafeArchiveError, match=expected):
        FmpyComponent("evil", evil, unzip_dir=work / "unzipped")
    assert not (work / "unzipped").exists()  # checked completely before anything is written


@pytest.mark.parametrize("kind", sorted(EVIL_MEMBERS))
def test_ssp_archive_with_unsafe_member_is_refused(dist: Path, work: Path, kind: str) -> None:
    evil = _evil_copy(dist / "hst_coupled.ssp", work / "evil.ssp", kind)
    with pytest.raises(SSPError, match=MESSAGES.get(kind, "path traversal")):
        open_ssp(evil)


def test_zip_bomb_is_refused_before_extraction(work: Path) -> None:
    bomb = work / "bomb.zip"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr("big.bin", bytes(8 * 2**20))
    with pytest.raises(UnsafeArchiveError, match="bound"):
        safe_extract(bomb, work / "out", max_bytes=2**20)
    assert not (work / "out").exists()


# ------------------------------------------------------------------------------------------------- XML
SSD = (
    b'<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    b'name="x" version="1.0"><ssd:System name="x"/></ssd:SystemStructureDescription>'
)
LAUGHS = (
    b'<!DOCTYPE lolz [<!ENTITY lol "lol">'
    + b"".join(
        f'<!ENTITY lol{i} "{("&lol" + (str(i - 1) if i > 1 else "") + ";") * 10}">'.encode() for i in range(1, 10)
    )
    + b"]>"
)
XXE = b'<!DOCTYPE x [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>'
EXTERNAL_DTD = b'<!DOCTYPE x SYSTEM "http://127.0.0.1:9/evil.dtd">'
PARAMETER_ENTITY = b'<!DOCTYPE x [<!ENTITY % p SYSTEM "file:///etc/passwd"> %p;]>'
DECL = b'<?xml version="1.0" encoding="UTF-8"?>\n'


def _with_body(doctype: bytes, use: bytes = b"") -> bytes:
    body = SSD.replace(b'name="x" version', b'name="x' + use + b'" version') if use else SSD
    return DECL + doctype + b"\n" + body


HIDDEN = {
    "plain_bomb": _with_body(LAUGHS, b"&lol9;"),
    "plain_xxe": _with_body(XXE, b"&xxe;"),
    "external_dtd": _with_body(EXTERNAL_DTD),
    "parameter_entity": _with_body(PARAMETER_ENTITY),
    # a naive check of the first kilobytes misses a DOCTYPE behind a long comment ...
    "after_long_comment": DECL + b"<!--" + b" " * 10_000 + b"-->\n" + EXTERNAL_DTD + b"\n" + SSD,
    # ... and a byte search for "<!DOCTYPE" / "<!ENTITY" misses them in UTF-16
    "utf16_bomb": _with_body(LAUGHS, b"&lol9;").replace(b"UTF-8", b"UTF-16").decode().encode("utf-16"),
    "utf16_xxe": _with_body(XXE, b"&xxe;").replace(b"UTF-8", b"UTF-16").decode().encode("utf-16"),
    "utf16be_no_declaration": b"\xfe\xff"
    + (XXE + SSD.replace(b'name="x" version', b'name="&xxe;" version')).decode().encode("utf-16-be"),
    "doctype_newline": DECL + b"<!DOCTYPE\nx\n[\n<!ENTITY\na\n'aaaa'\n>\n]\n>\n" + SSD,
}


@pytest.mark.parametrize("case", sorted(HIDDEN))
def test_ssd_with_doctype_or_entities_is_refused_however_it_is_hidden(case: str) -> None:
    data = HIDDEN[case]
    t0 = time.perf_counter()
    with pytest.raises(SSPError, match="DOCTYPE/ENTITY declarations are not allowed"):
        read_ssd(data, f"{case}.ssd")
    with pytest.raises(UnsafeXMLError):
        check_xml(data, case)
    assert time.perf_counter() - t0 < 1.0  # refused before any expansion


def test_the_hidden_variants_defeat_a_naive_text_check() -> None:
    """The variants above are not contrived: a check of the first 4 kB for ``<!DOCTYPE`` plus a byte search for
    ``<!ENTITY`` (what ssp.py did before) lets these through."""

    def naive_rejects(data: bytes) -> bool:
        return b"<!DOCTYPE" in data[:4096].upper() or b"<!ENTITY" in data.upper()

    missed = {c for c, d in HIDDEN.items() if not naive_rejects(d)}
    assert {"after_long_comment", "utf16_bomb", "utf16_xxe", "utf16be_no_declaration"} <= missed


def test_ssv_and_ssp_with_entities_are_refused(dist: Path, work: Path) -> None:
    ssv = (
        DECL + XXE + b'\n<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'
        b' version="1.0" name="&xxe;"><ssv:Parameters/></ssv:ParameterSet>'
    )
    with pytest.raises(SSPError, match="DOCTYPE"):
        read_ssv(ssv.replace(b"UTF-8", b"UTF-16").decode().encode("utf-16"))
    evil = work / "evil.ssp"
    with zipfile.ZipFile(dist / "hst_coupled.ssp") as zin, zipfile.ZipFile(evil, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename.endswith(".ssv"):
                data = data.replace(b"?>", b"?>\n" + LAUGHS, 1)
            zout.writestr(item, data)
    with pytest.raises(SSPError, match="DOCTYPE"):
        open_ssp(evil)


def test_plain_ssd_still_parses() -> None:
    assert read_ssd(DECL + SSD).name == "x"
    assert read_ssd(SSD.decode().encode("utf-16")).name == "x"


@pytest.mark.parametrize("doctype", [XXE, LAUGHS])
def test_fmu_with_entities_in_its_model_description_is_refused(dist: Path, work: Path, doctype: bytes) -> None:
    """fmpy parses modelDescription.xml with lxml, which expands internal entities: FmpyComponent checks the
    XML first."""
    evil = work / "evil.fmu"
    with zipfile.ZipFile(dist / "thermal.fmu") as zin, zipfile.ZipFile(evil, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b"?>", b"?>\n" + doctype, 1)
            zout.writestr(item, data)
    with pytest.raises(FmuError, match="DOCTYPE/ENTITY declarations are not allowed"):
        FmpyComponent("evil", evil)


# ------------------------------------------------------------------------------------------------- states
HEADER = struct.Struct("<8sI32s")


def _framed(payload: bytes, version: int = 1) -> bytes:
    return HEADER.pack(b"TFSTATE\x00", version, hashlib.sha256(payload).digest()) + payload


class _RunsCode:
    """Unpickling this would create the marker file: proof that the loader executed code."""

    marker = ""

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _npz(**arrays: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _forged_shape_npz() -> bytes:
    """An npz whose array header declares 10^12 doubles but holds 8 bytes (a memory bomb on a naive load)."""
    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(head, {"descr": "<f8", "fortran_order": False, "shape": (10**12,)})
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("x.npy", head.getvalue() + bytes(8))
        z.writestr("__model_id__.npy", _npy(np.frombuffer(b"ThermoflutterStructure", np.uint8)))
    return buf.getvalue()


def _npy(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, arr)
    return buf.getvalue()


def _states(dist: Path, tmp: Path) -> dict[str, tuple[bytes, str]]:
    """Blobs that must be refused, with the words of the expected reason."""
    other = FmpyComponent("other", dist / "thermal.fmu")
    other.setup(0.0, {})
    s = other.save_state()
    thermal_blob = other.serialize_state(s)
    other.free_state(s)
    other.terminate()
    comp = FmpyComponent("probe", dist / "structure.fmu")
    comp.setup(0.0, {})
    s = comp.save_state()
    good = comp.serialize_state(s)
    comp.free_state(s)
    comp.terminate()
    payload = good[HEADER.size :]
    model_id = np.frombuffer(b"ThermoflutterStructure", np.uint8)
    _RunsCode.marker = str(tmp / "pickle_ran")
    evil_obj = np.empty(1, dtype=object)
    evil_obj[0] = _RunsCode()
    flipped = bytearray(good)
    flipped[-40] ^= 0x01
    compressed = io.BytesIO()
    np.savez_compressed(compressed, __model_id__=model_id, x=np.zeros(4))
    return {
        "other_fmu": (thermal_blob, "belongs to model 'ThermoflutterThermal'"),
        "truncated": (good[: len(good) // 2], "checksum mismatch"),
        "header_only": (good[:20], "too short"),
        "checksum": (bytes(flipped), "checksum mismatch"),
        "version": (_framed(payload, version=2), "version 2 is not supported"),
        "pickle_object_array": (_framed(_npz(__model_id__=model_id, model=evil_obj)), "no pickle"),
        "raw_pickle": (__import__("pickle").dumps({"model": _RunsCode()}), "no thermoflutter header"),
        "forged_shape": (_framed(_forged_shape_npz()), "declares shape"),
        "compressed": (_framed(compressed.getvalue()), "compressed"),
        "not_a_zip": (_framed(b"PK\x03\x04" + bytes(100)), "unreadable"),
        # well-formed, right model, but forged contents: caught by the facade and the model, nothing broadcast
        "input_shape": (
            _reencoded(good, lambda st: st["inputs"].__setitem__("N_T", np.zeros(1))),
            "input N_T has shape (1,)",
        ),
        "input_missing": (_reencoded(good, lambda st: st["inputs"].pop("M_T_W")), "are not this FMU's"),
        "model_shape": (_reencoded(good, lambda st: st["model"].__setitem__("u", np.zeros(3))), "shape (3,)"),
        "model_missing": (_reencoded(good, lambda st: st["model"].pop("v")), "'v'"),
    }


def _reencoded(blob: bytes, edit) -> bytes:
    """A structure state decoded, edited and encoded again with the FMU's own codec (valid checksum)."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "fmus" / "common"))
    from fmu_support.state_codec import decode_state, encode_state

    state = decode_state(blob, "ThermoflutterStructure")
    edit(state)
    return encode_state(state, "ThermoflutterStructure")


def test_foreign_serialized_states_are_rejected_and_the_instance_recovers(dist: Path, tmp_path: Path) -> None:
    """Through fmpy on a real instance: each blob deserializes to an error state, setFMUstate logs the reason
    and fails, the instance refuses to step until a valid state is set, and nothing was unpickled."""
    blobs = _states(dist, tmp_path)
    comp = FmpyComponent("target", dist / "structure.fmu")
    comp.setup(0.0, {})
    comp.do_step(0.0, 0.1)
    good = comp.save_state()
    for case, (blob, reason) in blobs.items():
        bad = comp.deserialize_state(blob)
        with pytest.raises(FmuError, match="setFMUstate rejected the state") as info:
            comp.restore_state(bad)
        assert reason in str(info.value), (case, str(info.value))
        assert info.value.component == "target"
        with pytest.raises(StepRejected, match="setFMUstate rejected"):
            comp.do_step(0.1, 0.1)
        comp.free_state(bad)
        comp.restore_state(good)
        comp.do_step(0.1, 0.1)
    comp.free_state(good)
    comp.terminate()
    assert not os.path.exists(_RunsCode.marker)
