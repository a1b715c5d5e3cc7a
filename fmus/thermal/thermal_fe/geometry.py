"""Frames, angles and the solar-flux geometry of the boom (single source of the conventions).

Conventions (used by the thermal and the structural model and by the master)::

                     +Y  (toward the sun; lit side faces +Y)
                      ^
        sun rays      |        s = (-sin(beta), cos(beta), 0)   unit vector toward the sun
        (-s)  \\      |
               \\     |   phi = 0 : sub-solar line at Omega = 0 (wall point on +Y)
                \\    |
      root o==========|==========================> +X   undeformed boom axis, root (x = 0) -> tip (x = L)
                      |
                      .  Z = X x Y (out of the paper)

      cross-section seen from the tip (looking toward -X):

                 +Y (phi = 0)
                  |
            . --- + --- .
           /      |      \\
          |       o-------|--> +Z (phi = +pi/2)
           \\             /
            ' --------- '

* Inertial X along the undeformed boom, root -> tip; Y points from the boom toward the sun; Z = X x Y.
* The circumferential angle phi is body-fixed, measured from +Y toward +Z. A wall point of the middle
  surface is y = R cos(phi), z = R sin(phi).
* The boom spins with rate Omega about +X.  A body-fixed generator phi sits at the inertial angle
  phi + Omega t, so the incident flux is proportional to max(cos(phi + Omega t), 0) (paper eq. (1)); the
  sub-solar generator is phi_ss(t) = -Omega t.  At Omega = 0 the sub-solar line is phi = 0.
* beta is the angle between the rays and the plane normal to the boom axis (beta = 0: rays perpendicular
  to the boom).  The unit vector toward the sun is s = (-sin(beta), cos(beta), 0).
* V is the lateral displacement along +Y, W along +Z.  For the deformed axis tangent t ~ (1, V', 0) the
  component of s normal to the axis has magnitude |s - (s.t) t| = cos(beta - V') exactly (t normalized),
  the flux factor c_beta of eq. (1).  Uncoupled analysis: c_beta = cos(beta).
* A boom heated on +Y expands on +Y and bends toward -Y (thermal moment M_T_V = int E alpha_T T y dA > 0 gives
  curvature V'' = -M_T_V / EI).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = [
    "sun_vector",
    "flux_factor",
    "flux_factor_slope_derivative",
    "wall_point",
    "subsolar_angle",
    "wrap_angle",
]


def sun_vector(beta: float) -> npt.NDArray[np.float64]:
    """Unit vector toward the sun in the inertial frame: s = (-sin(beta), cos(beta), 0)."""
    return np.array([-np.sin(beta), np.cos(beta), 0.0])


def flux_factor(beta: float, slope_V: npt.ArrayLike, coupled: bool = True) -> npt.NDArray[np.float64]:
    """Projected flux factor c_beta of eq. (1): cos(beta - V') (coupled) or cos(beta) (uncoupled).

    Equals |s - (s.t) t| for the unit tangent t = (1, V', 0)/sqrt(1 + V'^2) of the deformed axis.
    """
    slope_V = np.asarray(slope_V, dtype=float)
    factor: npt.NDArray[np.float64] = np.cos(beta - slope_V) if coupled else np.full(slope_V.shape, np.cos(beta))
    return factor


def flux_factor_slope_derivative(beta: float, slope_V: npt.ArrayLike, coupled: bool = True) -> npt.NDArray[np.float64]:
    """d c_beta / d V' = sin(beta - V') (coupled) or 0 (uncoupled)."""
    slope_V = np.asarray(slope_V, dtype=float)
    derivative: npt.NDArray[np.float64] = np.sin(beta - slope_V) if coupled else np.zeros(slope_V.shape)
    return derivative


def slope_in_sun_frame(slope: npt.ArrayLike, attitude: float) -> npt.NDArray[np.float64]:
    """The boom's slope in the sun's (inertial) frame from its slope relative to the spacecraft and the
    spacecraft's small attitude angle in the same plane: slope + attitude, so the flux factor becomes
    cos(beta - dV/dx - theta_bus) (issue 13: the spacecraft turns the clamp). The one place of this sum."""
    turned: npt.NDArray[np.float64] = np.asarray(slope, dtype=float) + float(attitude)
    return turned


def wall_point(phi: npt.ArrayLike, R: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Middle-surface wall point (y, z) = (R cos(phi), R sin(phi))."""
    phi = np.asarray(phi, dtype=float)
    return R * np.cos(phi), R * np.sin(phi)


def subsolar_angle(Omega: float, t: float) -> float:
    """Body-fixed angle of the sub-solar generator, phi_ss = -Omega t, wrapped to [-pi, pi)."""
    return float(wrap_angle(-Omega * t))


def wrap_angle(a: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Wrap an angle (array) to [-pi, pi) (a scalar angle gives a NumPy float64 scalar)."""
    wrapped: npt.NDArray[np.float64] = np.mod(np.asarray(a, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    return wrapped
