"""Untrusted FMU/SSP files: safe extraction of the ZIP archives and safe parsing of their XML.

* :func:`safe_extract`: no member may land outside the target folder (absolute names, ``..``, drive letters),
  no symbolic links, no device files, and a bound on the total uncompressed size (ZIP bombs); the archive
  is checked completely before the first byte is written.
* :func:`check_xml`: XML with a document type declaration is refused (internal entity bombs such as "billion
  laughs", external entities and external DTDs), whatever its encoding: the check runs the expat parser
  itself with handlers that stop at the first DOCTYPE, entity declaration or external entity reference,
  so a declaration hidden behind a long comment, in UTF-16, or after a byte-order mark is seen as well.
"""

from __future__ import annotations

import stat
import zipfile
from pathlib import Path, PurePosixPath
from typing import NoReturn
from xml.parsers import expat

MAX_UNCOMPRESSED_BYTES = 2 * 1024**3  # 2 GiB: far above any FMU/SSP of this project


class UnsafeArchiveError(ValueError):
    """An archive member is absolute, climbs out of the extraction folder (zip-slip), is a link or a special
    file, or the archive would expand beyond the size bound."""


class UnsafeXMLError(ValueError):
    """An XML document with a DOCTYPE, an entity declaration or an external entity reference."""


def _check_member(archive: str | Path, info: zipfile.ZipInfo, dest: Path) -> None:
    name = info.filename
    label = Path(archive).name
    pure = PurePosixPath(name.replace("\\", "/"))
    if pure.is_absolute() or ".." in pure.parts or (pure.parts and ":" in pure.parts[0]) or "\x00" in name:
        raise UnsafeArchiveError(
            f"{label}: member {name!r} would be written outside the extraction folder (path traversal refused)"
        )
    mode = info.external_attr >> 16
    if info.create_system == 3 and mode:  # Unix attributes
        if stat.S_ISLNK(mode):
            raise UnsafeArchiveError(f"{label}: member {name!r} is a symbolic link (links are refused)")
        if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode) or stat.S_IFMT(mode) == 0):
            raise UnsafeArchiveError(f"{label}: member {name!r} is a special file (refused)")
    target = (dest / pure).resolve()
    if target != dest and dest not in target.parents:
        raise UnsafeArchiveError(f"{label}: member {name!r} escapes the extraction folder")


def safe_extract(archive: str | Path, dest: str | Path, max_bytes: int = MAX_UNCOMPRESSED_BYTES) -> Path:
    """Extract ``archive`` into ``dest`` after checking every member (see the module docstring); raises
    :class:`UnsafeArchiveError` and writes nothing if any member is refused."""
    dest = Path(dest).resolve()
    with zipfile.ZipFile(archive) as zf:
        infos = zf.infolist()
        total = 0
        for info in infos:
            _check_member(archive, info, dest)
            total += info.file_size
        if total > max_bytes:
            raise UnsafeArchiveError(
                f"{Path(archive).name}: expands to {total} bytes, more than the bound of {max_bytes} bytes (refused)"
            )
        dest.mkdir(parents=True, exist_ok=True)
        zf.extractall(dest)
    return dest


def check_xml(data: bytes, what: str) -> None:
    """Raise :class:`UnsafeXMLError` if ``data`` declares a DOCTYPE or entities, or references an external
    entity; malformed XML raises :class:`ValueError` with expat's message. Nothing is expanded or fetched:
    expat reports the DOCTYPE before it reads the declarations in it."""

    def refuse(*_args: object) -> NoReturn:  # every handler's signature (external entities: -> int)
        raise UnsafeXMLError(
            f"{what}: DOCTYPE/ENTITY declarations are not allowed (entity expansion and external entities are refused)"
        )

    parser = expat.ParserCreate()
    parser.StartDoctypeDeclHandler = refuse
    parser.EntityDeclHandler = refuse
    parser.UnparsedEntityDeclHandler = refuse
    parser.ExternalEntityRefHandler = refuse
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise ValueError(f"{what}: not well-formed XML: {exc}") from exc
