"""Glue shared by the thermoflutter FMUs (shipped byte-identical inside each FMU).

Only this package and the FMU scripts import pythonfmu; the numerics (``thermal_fe``, ``beam_fe``) do not.
"""

from .facade import FacadeBase, hold_module_dict, read_build_config
from .state_codec import StateFormatError, decode_state, encode_state

__all__ = ["FacadeBase", "hold_module_dict", "read_build_config", "encode_state", "decode_state", "StateFormatError"]
