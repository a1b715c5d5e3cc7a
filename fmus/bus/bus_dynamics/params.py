"""Parameters of the rigid bus (SI); each declared once with its unit, range and description."""

from __future__ import annotations

from dataclasses import dataclass

from parameter_schema import DeclaredParameters, ParameterError, parameter

__all__ = ["BusParams", "ParameterError"]


@dataclass
class BusParams(DeclaredParameters):
    """A rigid spacecraft turning by small angles theta_V (about +Z, the sense of the boom's psi_V) and theta_W
    (about -Y, the sense of psi_W), the boom clamped at ``r_attach`` along +X from its centre of mass:

        J_V theta_V'' = M_V + r_attach F_V - Kp theta_V - Kd theta_V',
        J_W theta_W'' = M_W + r_attach F_W - Kp theta_W - Kd theta_W',

    with (F_V, F_W, M_V, M_W) the loads the boom exerts at the clamp (the structural FMU's root loads). The
    centre of mass does not translate (its mass is taken as large against the boom's); the clamp moves with the
    rotation, a_attach = r_attach theta''."""

    J_V: float = parameter(1000.0, "kg.m2", "moment of inertia about +Z (attitude theta_V in the XY plane)", gt=0.0)
    J_W: float = parameter(1000.0, "kg.m2", "moment of inertia about -Y (attitude theta_W in the XZ plane)", gt=0.0)
    r_attach: float = parameter(0.0, "m", "distance along +X from the bus centre of mass to the clamp", ge=0.0)
    Kp: float = parameter(0.0, "N.m/rad", "proportional gain of the attitude controller; 0: no control", ge=0.0)
    Kd: float = parameter(0.0, "N.m.s/rad", "derivative gain of the attitude controller; 0: no control", ge=0.0)
