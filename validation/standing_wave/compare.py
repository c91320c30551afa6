"""A standing wave's energy decaying by viscosity, against linear theory: the viscous wave under
its free surface (Lamb 1932, §349) and the Stokes layers on the walls (Lamb 1932, §347;
Keulegan 1959).

python validation/standing_wave/compare.py [OUT] [REFINEMENT] [--quick]
"""

from __future__ import annotations

import cmath
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.output import read_series
from emps.run import run_case
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
MODE = 2  # the wave cos(k x), k = MODE π / L: its crests at the walls and at mid-tank
AMPLITUDE = 0.02  # m: a k = 0.13, small enough for linear theory
#: The energy's peaks fitted from here (its first quarter period has the settled surface's
#: start) to where the wave keeps this share of its energy (below it the water's own noise,
#: some 10⁻³ J/m, is a tenth of the peak).
FIT_FROM = 0.2  # s
FIT_DOWN_TO = 0.03


def case_of(base: emps.Case) -> emps.Case:
    """`base` with its flat pool's surface raised by AMPLITUDE cos(k x), in steps of one spacing
    in height, columns of equal height merged."""
    data = base.model_dump(mode="json", exclude_none=True)
    l0 = data["numerics"]["particle_spacing"]
    (x0, x1), (y0, h) = data["geometry"]["water"][0]["x"], data["geometry"]["water"][0]["y"]
    k = MODE * np.pi / (x1 - x0)
    columns = round((x1 - x0) / l0)
    top = [h + l0 * round(AMPLITUDE * np.cos(k * (i + 0.5) * l0) / l0) for i in range(columns)]
    water, start = [], 0
    for i in range(1, columns + 1):
        if i == columns or abs(top[i] - top[start]) > 1e-12:
            water.append({"x": [round(x0 + start * l0, 9), round(x0 + i * l0, 9)], "y": [y0, round(top[start], 9)]})
            start = i
    data["geometry"]["water"] = water
    return emps.parse_case(data, base.source)


def free_surface_decay(nu: float, g: float, k: float) -> complex:
    """The root s = -γ + i ω of Lamb's exact relation for a viscous wave of wavenumber k on deep
    water, (s + 2 ν k²)² + g k = 4 ν² k⁴ (1 + s / (ν k²))^½ (Lamb 1932, Hydrodynamics, §349):
    its energy decays at 2 γ, which is 4 ν k² to first order in ν and 11 % under it at this
    case's ν k² / ω = 0.025 (found by Newton's iteration from the first-order root)."""

    def f(s: complex) -> complex:
        return (s + 2 * nu * k * k) ** 2 + g * k - 4 * nu**2 * k**4 * cmath.sqrt(1 + s / (nu * k * k))

    s = complex(-2 * nu * k * k, np.sqrt(g * k))
    for _ in range(50):
        step = f(s) / ((f(s + 1e-7) - f(s - 1e-7)) / 2e-7)
        s -= step
        if abs(step) < 1e-13:
            break
    return s


def theory(nu: float, g: float, length: float, depth: float) -> dict[str, float]:
    """The wave's frequency and the rate at which its energy E = ρ g a² L / 4 decays: the free
    surface's viscous wave by Lamb's exact relation ([`free_surface_decay`]; the bottom, k h = π
    deep, changes it by e^(-2 k h) = 0.2 %), its frequency by (tanh k h)^½ for the depth; and the
    walls' Stokes layers, ρ (ν ω / 8)^½ U² per unit area of wall with U the potential flow's slip
    velocity there (Lamb 1932, §347; Keulegan 1959, J. Fluid Mech. 6, 33–50, for the walls of a
    basin): the bottom under u = a ω sin(k x) / sinh(k h), the end walls beside v = a ω sinh(k
    (y + h)) / sinh(k h)."""
    k = MODE * np.pi / length
    s = free_surface_decay(nu, g, k)
    omega = s.imag * np.sqrt(np.tanh(k * depth))
    layer = np.sqrt(nu * omega / 8.0)  # × ρ U² per unit area, U in units of a ω
    energy = g * length / 4.0  # × ρ a²
    sh = np.sinh(k * depth)
    bottom = layer * omega**2 * (length / 2.0) / sh**2
    ends = 2.0 * layer * omega**2 * (np.sinh(2 * k * depth) / (4 * k) - depth / 2.0) / sh**2
    return {
        "omega": float(omega),
        "surface": float(-2 * s.real),
        "bottom": float(bottom / energy),
        "ends": float(ends / energy),
        "total": float(-2 * s.real + (bottom + ends) / energy),
        "stokes_thickness": float(np.sqrt(2 * nu / omega)),
    }


def peaks(t: np.ndarray, e: np.ndarray, half_period: float) -> tuple[np.ndarray, np.ndarray]:
    """The kinetic energy's largest value in each half period (it peaks twice a period, when the
    surface is flat and the wave's energy all kinetic)."""
    edges = np.arange(0.0, t[-1], half_period)
    out_t, out_e = [], []
    for a in edges:
        inside = (t >= a) & (t < a + half_period)
        if inside.sum() > 2:
            j = np.argmax(np.where(inside, e, -np.inf))
            if inside[max(j - 1, 0)] and inside[min(j + 1, len(t) - 1)]:  # a peak, not the window's edge
                out_t.append(t[j])
                out_e.append(e[j])
    return np.array(out_t), np.array(out_e)


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    base = refined(folder_case(FOLDER, quick), refinement)
    pool = base.geometry.water[0]  # the flat pool, before case_of lays the wave's surface over it
    case = case_of(base)
    run_case(case, out, progress=False)
    s = read_series(out / "timeseries.csv")
    tank = case.geometry.tank
    length, depth = tank.x[1] - tank.x[0], pool.y[1] - pool.y[0]
    nu, g, l0 = case.fluid.kinematic_viscosity, case.gravity, case.numerics.particle_spacing
    expected = theory(nu, g, length, depth)
    t, e = s["t"], s["kinetic_energy"]
    tp, ep = peaks(t, e, np.pi / expected["omega"])
    fit = (tp >= FIT_FROM) & (ep >= FIT_DOWN_TO * ep[0])
    slope, intercept = np.polyfit(tp[fit], np.log(ep[fit]), 1)
    rate = -float(slope)
    error = abs(rate - expected["total"]) / expected["total"]
    # The viscosity at which the theory gives the measured rate: ν_eff (the theory's rate grows
    # with ν; solved by bisection).
    lo, hi = 0.0, 10 * nu
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if theory(mid, g, length, depth)["total"] < rate else (lo, mid)
    nu_eff = 0.5 * (lo + hi)
    period = np.diff(tp[fit]).mean() * 2
    checks = [
        Check(
            "the standing wave's energy decay rate against linear theory's (the free surface's viscous wave and the walls' "
            "Stokes layers), relative difference",
            error,
            0.10,
            "the theory leaves out terms of some 2 % each: the walls' layers (28 % of the decay) to first order in their "
            "thickness over the depth, δ / h = 0.07, and the wall's no-slip line within half a spacing of the wall's, l0 / 2δ "
            "= 0.07 of their share at l0; the wave's nonlinearity, (a k)² = 0.016; and the staircase start's shorter waves, "
            "some 1 % of the energy: 10 %",
        ),
    ]
    figures = {
        "rate": rate,
        "theory": expected,
        "effective_viscosity": nu_eff,
        "viscosity": nu,
        "period": float(period),
        "period_theory": float(2 * np.pi / expected["omega"]),
        "peaks_fitted": int(fit.sum()),
    }

    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.semilogy(t, np.maximum(e, 1e-6), color="C0", lw=0.8, label="emps: the water's kinetic energy")
    ax.semilogy(tp[fit], ep[fit], "C0o", ms=4, label=f"its peaks, fitted: decay rate {rate:.3f} /s")
    ref = np.exp(intercept) * np.exp(-expected["total"] * (t - 0.0))
    ax.semilogy(
        t,
        ref,
        "k--",
        lw=1,
        label=f"theory: {expected['total']:.3f} /s (the free surface's {expected['surface']:.3f}, walls "
        f"{expected['bottom'] + expected['ends']:.3f})",
    )
    ax.set_xlabel("t (s)")
    ax.set_ylabel("kinetic energy (J/m)")
    ax.set_ylim(max(1e-4, e.max() * 1e-3), e.max() * 2)
    ax.set_title(
        f"A standing wave's decay, ν = {nu:g} m²/s, l0 = {1000 * l0:g} mm: {100 * error:.1f} % off theory; "
        f"the theory's ν for the measured rate {nu_eff:.2e} m²/s",
        fontsize=9,
    )
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    plot = saved_figure(fig, out / "standing_wave.png", dpi=110)
    return Report("standing_wave", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)
