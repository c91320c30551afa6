"""Open channel: inflow at the set discharge, free overfall, and the particle balance."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from conftest import CASES
from emps.output import read_series
from emps.run import run_case


def test_outflow_matches_the_inflow_and_particles_balance(results):
    case = emps.load_case(CASES / "validation" / "short_channel.toml")
    out = results / "short_channel"
    summary = run_case(case, out, progress=False)
    s = read_series(out / "timeseries.csv")
    q = case.geometry.channel.discharge
    initial = s["particles"][0]
    # Mass balance, exact: the count changes by what the inflow created minus what the sink removed.
    np.testing.assert_array_equal(s["particles"], initial + s["created"] - s["removed"])
    assert s["removed"][-1] > 1000
    steady = s["t"] > 2.0  # the front reaches the overfall after about 1 s
    means = {k: float(np.mean(s[k][steady])) for k in ("discharge_in", "discharge_mid", "discharge_out")}
    # Created particles carry q_in exactly on average; over a window they are whole columns of
    # rows × l0² of water, so the mean is off by up to one column over the window (0.4 % here).
    # The 5 % tolerance of the issue for the outflow after spin-up, and for mid-channel.
    column = round(case.geometry.channel.depth_in(case.gravity) / case.numerics.particle_spacing) * case.numerics.particle_spacing**2
    assert abs(means["discharge_in"] - q) <= column / (s["t"][-1] - 2.0)
    assert abs(means["discharge_out"] - q) < 0.05 * q, means
    assert abs(means["discharge_mid"] - q) < 0.05 * q, means
    (results / "short_channel.json").write_text(json.dumps({"q_in": q, **means, "wall_s": summary["wall_time_s"]}, indent=2))

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for k in ("discharge_in", "discharge_mid", "discharge_out"):
        ax.plot(s["t"], s[k], label=k.replace("discharge_", ""))
    ax.axhline(q, color="k", ls="--", lw=0.8, label="q_in")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("discharge (m²/s)")
    ax.set_title(f"Short channel: mean outflow after 2 s {means['discharge_out']:.4f} m²/s for q_in = {q} m²/s", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.savefig(results / "short_channel.png", dpi=120, bbox_inches="tight")
    plt.close(fig)

    # Depth profile (averaged over the last 2 s) against Bernoulli along the frictionless bed:
    # h + q²/(2 g h²) = 1.5 h_c + I s, starting from the critical depth h_c at the inlet. The
    # inlet depth within one spacing; downstream the simulated flow runs up to 13 % shallower
    # (faster) than Bernoulli (the inflow zone's particles sit on the lattice, n = n0, so they
    # carry no hydrostatic pressure); the bound 15 % covers that, and fails if it grows.
    d = read_series(out / "depth_profile.csv")
    g, slope, l0 = case.gravity, case.geometry.channel.slope, case.numerics.particle_spacing
    hc = (q * q / g) ** (1 / 3)

    def bernoulli(s_):
        lo, hi = 0.3 * hc, hc
        for _ in range(60):
            m = 0.5 * (lo + hi)
            lo, hi = (m, hi) if m + q * q / (2 * g * m * m) > 1.5 * hc + slope * s_ else (lo, m)
        return 0.5 * (lo + hi)

    assert abs(d["depth"][0] - hc) < l0
    middle = (d["s"] > 0.05) & (d["s"] < 0.55)
    expected = np.array([bernoulli(v) for v in d["s"][middle]])
    rel = (d["depth"][middle] - expected) / expected
    assert np.abs(rel).max() < 0.15, rel

    # The frames show inflow particles only upstream of the inlet section, fluid beyond it.
    import meshio

    last = sorted((out / "frames").glob("*.vtu"))[-1]
    m = meshio.read(last)
    theta = np.arctan(case.geometry.channel.slope)
    along = m.points[:, 0] * np.cos(theta) - m.points[:, 1] * np.sin(theta)
    assert np.all(along[m.point_data["kind"] == emps.INFLOW] < 0)
    assert np.all(m.points[m.point_data["kind"] == emps.FLUID, 1] > -np.tan(theta) * 0.6 - 0.1)
