"""Safe extraction of FMU/SSP archives (ZIP): no member may land outside the target folder."""

from __future__ import annotations

import zipfile
from pathlib import Path, PurePosixPath


class UnsafeArchiveError(ValueError):
    """An archive member is absolute or climbs out of the extraction folder (zip-slip)."""


def safe_extract(archive: str | Path, dest: str | Path) -> Path:
    """Extract ``archive`` into ``dest``, refusing absolute members and ``..`` path traversal."""
    dest = Path(dest).resolve()
    dest.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(archive) as zf:
        for info in zf.infolist():
            name = info.filename
            pure = PurePosixPath(name.replace("\\", "/"))
            if pure.is_absolute() or ".." in pure.parts or (pure.parts and ":" in pure.parts[0]):
                raise UnsafeArchiveError(f"{Path(archive).name}: member {name!r} would be written outside the "
                                         "extraction folder (path traversal refused)")
            target = (dest / pure).resolve()
            if target != dest and dest not in target.parents:
                raise UnsafeArchiveError(f"{Path(archive).name}: member {name!r} escapes the extraction folder")
        zf.extractall(dest)
    return dest
