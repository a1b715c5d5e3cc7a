"""The boom on a rigid bus in process (thermoflutter.analysis.spacecraft.BeamOnBus): its modes against the exact
hub-beam solution, the clamped limit, the rigid-body modes, and the monolithic time stepping's conservation of
angular momentum and its clamped limit (docs/spacecraft.md)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from beam_fe import BeamModel, BeamParams
from bus_dynamics import BusModel, BusParams
from thermal_fe import ThermalModel, ThermalParams
from thermoflutter.analysis.hub_beam import hub_beam_frequencies
from thermoflutter.analysis.monolithic import MonolithicSolver
from thermoflutter.analysis.spacecraft import BeamOnBus

HST = BeamParams()


def _tube(p: BeamParams) -> tuple[float, float]:
    """EI [N m^2] and mass per length [kg/m] of the thin-walled circular tube (R, h)."""
    return p.E * math.pi * p.R**3 * p.h, p.rho * 2.0 * math.pi * p.R * p.h


def test_the_exact_hub_beam_solution_has_the_known_limits() -> None:
    """The oracle itself: J -> infinity without tip mass gives the clamped-free roots b L = 1.8751, 4.6941, 7.8548
    (to 1e-9); J -> 0 at r = 0 the pinned-free ones (tan b L = tanh b L: 3.9266, 7.0686)."""
    EI, m = _tube(HST)
    L = HST.L
    scale = math.sqrt(EI / m) / L**2
    clamped = hub_beam_frequencies(3, L, EI, m, J=1e15)
    for got, bl in zip(clamped, (1.8751040687, 4.6940911330, 7.8547574382), strict=True):
        assert got == pytest.approx(bl**2 * scale, rel=1e-9)
    pinned = hub_beam_frequencies(2, L, EI, m, J=1e-12)
    for got, bl in zip(pinned, (3.9266023120, 7.0685827547), strict=True):
        assert got == pytest.approx(bl**2 * scale, rel=1e-8)


@pytest.mark.parametrize("J, r", [(100.0, 0.0), (100.0, 2.1), (1000.0, 0.0), (30.0, 0.5)])
def test_free_bus_frequencies_match_the_exact_hub_beam_solution(J: float, r: float) -> None:
    """HST boom (tip mass 1.734 kg) on a free bus: the two lowest elastic frequencies of the FE model with the bus
    rotation as a DOF against the exact Euler-Bernoulli hub-beam solution. The issue's bound is 0.5 %. The FE
    beam is shear deformable with rotary inertia, so it differs from Euler-Bernoulli by a model error that the
    clamped boom measures (1.3e-5 for omega_1, 1.3e-4 for omega_2: (R/L)^2 and the mesh); on the hub each mode
    may differ by twice that."""
    EI, m = _tube(HST)
    modes, n_rigid = BeamOnBus(BeamModel(HST), BusModel(BusParams(J_V=J, J_W=J, r_attach=r))).modes(4)
    exact = hub_beam_frequencies(2, HST.L, EI, m, J=J, tip_mass=HST.tip_mass, r=r)
    clamped_fe = BeamModel(HST).eigensolution(4)[0][::2]  # V/W pairs
    clamped_eb = hub_beam_frequencies(2, HST.L, EI, m, J=1e15, tip_mass=HST.tip_mass)
    assert n_rigid == 2  # a free bus turns freely in both planes
    for k, w in enumerate(exact):
        model_error = abs(clamped_fe[k] / clamped_eb[k] - 1.0)
        for got in (modes[2 * k]["omega_rad_s"], modes[2 * k + 1]["omega_rad_s"]):  # V and W planes, degenerate
            assert got == pytest.approx(w, rel=2.0 * model_error + 1e-7)
            assert got == pytest.approx(w, rel=5e-3)
    assert {modes[0]["type"], modes[1]["type"]} == {"lateral", "transverse"}
    assert modes[0]["omega_rad_s"] > 1.02 * clamped_fe[0]  # a free bus stiffens the first mode (a node moves out)


def test_clamped_limit_of_the_modes() -> None:
    """J = 1e12 kg m^2: the elastic modes of boom + bus are the clamped boom's, to the inertia ratio (I_boom / J
    ~ 7e-11) and the eigensolver's rounding; the bus carries no kinetic energy."""
    modes, _ = BeamOnBus(BeamModel(HST), BusModel(BusParams(J_V=1e12, J_W=1e12))).modes(6)
    clamped = BeamModel(HST).eigensolution(6)[0]
    got = np.array([mode["omega_rad_s"] for mode in modes])
    np.testing.assert_allclose(got, clamped, rtol=1e-8)
    assert max(mode["bus_energy_share"] for mode in modes) < 1e-9


def test_a_controlled_bus_has_no_rigid_body_mode() -> None:
    """Kp > 0: the bus mode is the controller's, omega^2 = Kp / (J + I_boom) with the boom's inertia about the
    clamp, to (omega / omega_boom)^2 (the boom follows the slow rotation almost rigidly)."""
    J, Kp = 8.0e4, 3200.0
    system = BeamOnBus(BeamModel(HST), BusModel(BusParams(J_V=J, J_W=J, Kp=Kp)))
    modes, n_rigid = system.modes(2)
    i_boom = float(system.beam.rigid_mass[3, 3])
    w = math.sqrt(Kp / (J + i_boom))
    assert n_rigid == 0
    assert modes[0]["omega_rad_s"] == pytest.approx(w, rel=(w / 1.19) ** 2)
    assert modes[0]["bus_energy_share"] > 0.99


def _monolithic(bus: BusParams, beta_deg: float = 30.0) -> tuple[MonolithicSolver, BeamOnBus]:
    system = BeamOnBus(BeamModel(HST), BusModel(bus))
    solver = MonolithicSolver(ThermalModel(ThermalParams(beta=math.radians(beta_deg))), system)
    solver.initialize(0.0)
    return solver, system


@pytest.mark.parametrize("r", [0.0, 2.1])
def test_angular_momentum_of_boom_and_free_bus_is_conserved(r: float) -> None:
    """A free bus (Kp = Kd = 0, J = 100 kg m^2) under the boom heated from t = 0 (beta = 30 deg): no external
    torque (the thermal loads are internal), so the total angular momentum about the bus's centre of mass,
    J theta' + the boom's (rigid projection of M v), stays 0. Newmark's average acceleration conserves it exactly
    for a linear system; what is left is rounding: 1e-9 of the momentum the bus and the boom exchange (measured
    3e-11) over 200 s."""
    solver, system = _monolithic(BusParams(J_V=100.0, J_W=100.0, r_attach=r))
    total, bus = [], []
    for _ in range(2000):
        solver.step(0.1)
        total.append(system.angular_momentum()[0])
        bus.append(system.bus.J[0] * system.bus.rate[0])
    swing = np.max(np.abs(bus))
    assert swing > 0.05  # the bus does turn: 0.12 N m s
    assert np.max(np.abs(total)) < 1e-9 * swing
    # the same balance from the boom's own momentum output (beam_fe.BeamModel.momentum, with the clamp's rates)
    boom = system.momentum()
    assert boom["angular_momentum_V"] + r * boom["momentum_V"] + bus[-1] == pytest.approx(0.0, abs=1e-9 * swing)


def test_monolithic_clamped_limit() -> None:
    """J = 1e12 kg m^2 and r = 0: the spacecraft's monolithic run is the clamped boom's to 1e-9 of the peak tip
    deflection (the bus turns by ~1e-11 rad). The root loads are inertial only (a cantilever under thermal loads
    alone has no static reactions), small against the boom's bending, and the bus's attitude perturbs the heating
    by theta tan(beta) ~ 5e-11: measured 1.1e-9 of their peak, bound 1e-8."""
    solver, system = _monolithic(BusParams(J_V=1e12, J_W=1e12), beta_deg=80.0)
    clamped = MonolithicSolver(ThermalModel(ThermalParams(beta=math.radians(80.0))), BeamModel(HST))
    clamped.initialize(0.0)
    tip, tip_c, moment, moment_c = [], [], [], []
    for _ in range(300):
        solver.step(0.1)
        clamped.step(0.1)
        tip.append(system.beam.outputs()["tip_V"])
        tip_c.append(clamped.beam.outputs()["tip_V"])
        moment.append(system.root_loads()["root_moment_V"])
        moment_c.append(clamped.beam.root_loads()["root_moment_V"])
    peak = np.max(np.abs(tip_c))
    assert np.max(np.abs(np.subtract(tip, tip_c))) < 1e-9 * peak
    assert np.max(np.abs(np.subtract(moment, moment_c))) < 1e-8 * np.max(np.abs(moment_c))


def test_spinning_boom_on_a_bus_is_refused() -> None:
    with pytest.raises(ValueError, match="spinning boom"):
        BeamOnBus(BeamModel(dataclasses.replace(HST, Omega=0.5)), BusModel(BusParams()))


def test_flutter_growth_with_the_bus() -> None:
    """The full linear model with the bus (linear_stability(bus_params=...)), HST boom at beta = 80 deg:

    * J = 1e12 kg m^2: the clamped boom's eigenvalue to 1e-9;
    * the HST bus with its PD controller: the controller damps the boom's mode too; the shift of the growth rate
      (-1.20e-4 1/s) is the mode's damping -phi^T C phi / (2 phi^T M phi) from the controller's Kd (the boom + bus
      modes at beta = 0: -1.26e-4 1/s), to first order: within 10 %;
    * a free bus of 100 kg m^2: the flutter mode is the hub-beam mode (omega 1.5457 rad/s, within 0.1 % of the
      exact value; the heating stiffens it by < 1e-4), and its growth rate falls by half (kappa = 1/(omega tau) is
      smaller and the mode's slope pattern changes)."""
    from thermoflutter.analysis.linear_stability import linear_stability

    tp = ThermalParams(beta=math.radians(80.0))
    clamped = linear_stability(tp, HST)
    huge = linear_stability(tp, HST, bus_params=BusParams(J_V=1e12, J_W=1e12))
    # J/I_boom = 1.5e10 moves the eigenvalue by at most I_boom/(2 J) (3e-11 relative): what remains is round-off.
    # The bus row is eliminated against the boom's, which amplifies the eigenvalue's round-off eps |lambda| by up
    # to sqrt(J/I_boom) = 1.2e5 (symmetric scaling of the two blocks) per operation; a few hundred operations
    # (300 units). The growth rate, a small real part of lambda (omega/sigma = 1.7e3), is held to that absolute
    # scale, 9.6e-9 1/s, the frequency likewise (measured: 3.3e-12 and 3.0e-9 on one machine, 2.5e-9 in the
    # frequency on every basis of 20 to 60 modes).
    i_boom = HST.rho * 2 * math.pi * HST.R * HST.h * HST.L**3 / 3 + HST.tip_mass * HST.L**2  # about the clamp
    scale = 300 * math.sqrt(1e12 / i_boom) * np.finfo(float).eps * abs(clamped.eigenvalue)
    assert abs(huge.growth_rate_1_s - clamped.growth_rate_1_s) <= scale
    assert abs(huge.frequency_rad_s - clamped.frequency_rad_s) <= scale
    hst_bus = BusParams(J_V=8.0e4, J_W=8.0e4, Kp=3200.0, Kd=22400.0)
    controlled = linear_stability(tp, HST, bus_params=hst_bus)
    modes, _ = BeamOnBus(BeamModel(HST), BusModel(hst_bus)).modes(4)
    boom_mode = next(m for m in modes if m["bus_energy_share"] < 0.5)
    shift = controlled.growth_rate_1_s - clamped.growth_rate_1_s
    assert shift < 0.0
    assert shift == pytest.approx(boom_mode["growth_rate_1_s"], rel=0.1)
    free = linear_stability(tp, HST, bus_params=BusParams(J_V=100.0, J_W=100.0))
    EI, m = _tube(HST)
    exact = hub_beam_frequencies(1, HST.L, EI, m, J=100.0, tip_mass=HST.tip_mass)[0]
    assert free.frequency_rad_s == pytest.approx(exact, rel=1e-3)
    assert 0.3 * clamped.growth_rate_1_s < free.growth_rate_1_s < 0.7 * clamped.growth_rate_1_s


def test_the_bus_shifts_the_damping_boundary_of_thermal_flutter() -> None:
    """The flutter boundary in damping (LinearModel.critical_damping), HST boom at beta = 80 deg: at zeta_cr the
    flutter eigenvalue is on the imaginary axis (|growth| < 1e-12 1/s against 6.8e-4 undamped) and 5 % either side
    the sign flips; J = 1e12 gives the clamped boundary to 1e-6; the HST bus's controller lowers it (5.73e-4 ->
    4.73e-4) and a free light bus more (2.68e-4)."""
    from thermoflutter.analysis.linear_stability import LinearModel

    tp = ThermalParams(beta=math.radians(80.0))
    clamped = LinearModel(tp, HST, None, 40, None)
    zc_clamped = clamped.critical_damping()
    huge = LinearModel(tp, HST, None, 40, BusParams(J_V=1e12, J_W=1e12)).critical_damping()
    assert huge == pytest.approx(zc_clamped, rel=1e-6)
    previous = zc_clamped
    for bus in (BusParams(J_V=8.0e4, J_W=8.0e4, Kp=3200.0, Kd=22400.0), BusParams(J_V=100.0, J_W=100.0)):
        model = LinearModel(tp, HST, None, 40, bus)
        zc = model.critical_damping()
        assert abs(model.solve(zc).growth_rate_1_s) < 1e-12
        assert model.solve(0.95 * zc).growth_rate_1_s > 0.0 > model.solve(1.05 * zc).growth_rate_1_s
        assert zc < previous
        previous = zc
