"""Make the FMU-internal package ``beam_fe`` importable without installing the project."""

import sys
from pathlib import Path

_PKG_ROOT = Path(__file__).resolve().parents[2] / "fmus" / "structure"
if str(_PKG_ROOT) not in sys.path:
    sys.path.insert(0, str(_PKG_ROOT))
