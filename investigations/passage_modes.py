"""Is the ringing of the chambers an artefact of one lumped passage? The first mode of a valve
chamber, a d x l passage and a piston chamber, solved two ways: exactly, as a lossless
transmission line between two end compliances (the valve chamber's and the piston chamber's own
volumes), and as the model lumps it (the column's inertance rho l / A, half the bore's volume
added to each end).

    python investigations/passage_modes.py            # the reference drill
    python investigations/passage_modes.py --set S_R=26.5

The exact mode solves tan(k l) = Z w (C1 + C2) / (Z^2 w^2 C1 C2 - 1), k = w / c, Z = rho c / A,
C = V / beta (from the line's transfer matrix with Q1 = -j w C1 p1 and Q2 = j w C2 p2)."""

from __future__ import annotations

import argparse
import math

from scipy.optimize import brentq

import rockdrill as rd


def exact_mode(length, area, rho, beta, v1, v2):
    """First natural frequency (Hz) of a lossless line of `length` and `area` closed by the volumes
    v1, v2 (m^3) of oil of density rho and bulk modulus beta."""
    c = math.sqrt(beta / rho)
    z = rho * c / area
    c1, c2 = v1 / beta, v2 / beta

    def f(w):
        return math.sin(w * length / c) * (1 / z - z * w * w * c1 * c2) + w * (c1 + c2) * math.cos(w * length / c)

    grid = [2 * math.pi * hz for hz in range(10, 20_000, 10)]
    for a, b in zip(grid, grid[1:]):
        if f(a) * f(b) < 0:
            return brentq(f, a, b) / (2 * math.pi)
    raise ValueError("no mode below 20 kHz")


def lumped_mode(length, area, rho, beta, v1, v2):
    """The same as the model lumps it: inertance rho l / A between v1 and v2, each with half the bore."""
    inertance = rho * length / area
    c1, c2 = (v1 + area * length / 2) / beta, (v2 + area * length / 2) / beta
    return math.sqrt((c1 + c2) / (inertance * c1 * c2)) / (2 * math.pi)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("params", nargs="?", default="reference")
    ap.add_argument("--set", action="append", default=[], help="NAME=VALUE changes")
    a = ap.parse_args(argv)
    p = rd.load_params(a.params)
    if a.set:
        p = p.replace(dict(s.split("=", 1) for s in a.set))
    d = rd._core.derived(p.vector())
    rho, beta = p["oil_density_kg_m3"], p["oil_bulk_modulus_Pa"]
    n = p["passage_count"]
    area = n * math.pi / 4 * p["passage_diameter_m"] ** 2
    length = p["passage_length_m"]
    half = area * length / 2  # the set's chamber volumes include half of their passage
    v_valve = p["valve_chamber_volume_m3"] - half
    print(f"wave speed {math.sqrt(beta / rho):.0f} m/s, quarter-wave of the bore {math.sqrt(beta / rho) / (4 * length):.0f} Hz")
    print(f"{'chamber, piston at':<28} {'V valve':>8} {'V chamber':>10} {'exact':>8} {'lumped':>8} {'lumped/exact':>12}")
    cases = [("front, at the impact point", d["front_area_m2"], p["front_dead_volume_m3"], 0.0),
             ("front, at 40 mm", d["front_area_m2"], p["front_dead_volume_m3"], 0.040),
             ("rear, at 15 mm from S_max", d["rear_area_m2"], p["rear_dead_volume_m3"], 0.015),
             ("rear, at the impact point", d["rear_area_m2"], p["rear_dead_volume_m3"], p["max_stroke_m"])]
    for label, a_piston, dead, travel in cases:
        v_chamber = dead - half + a_piston * travel
        e = exact_mode(length, area, rho, beta, v_valve, v_chamber)
        lm = lumped_mode(length, area, rho, beta, v_valve, v_chamber)
        print(f"{label:<28} {v_valve * 1e6:7.1f}mL {v_chamber * 1e6:9.1f}mL {e:7.0f}Hz {lm:7.0f}Hz {lm / e - 1:+11.1%}")


if __name__ == "__main__":
    main()
