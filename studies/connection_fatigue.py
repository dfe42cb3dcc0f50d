"""Fatigue of the tether-top connection, curved against straight tethers, by tether length.

    python studies/connection_fatigue.py -o fatigue_out [--lengths 600 2000] [--realizations 4]
        [--duration 3600] [--spinup 300] [--curve DNV-D-seawater-cp] [--stress-per-newton 2e-4]

JONSWAP Hs 12 m, Tp 14 s, the paper's current, water depth = L + 35 m, 10 m node spacing; rainflow
cycles of the top slope at every time step after the spin-up. Writes connection_fatigue.nc (the
counts and the damage per case and model) and prints, per length, the means over the seas of the
curved/straight ratios of the damage-equivalent slope range and of Miner's sum.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--lengths", type=float, nargs="+", default=[600.0, 2000.0])
    parser.add_argument("--realizations", type=int, default=4)
    parser.add_argument("--duration", type=float, default=3600.0, help="counted record per sea (s), after the spin-up")
    parser.add_argument("--spinup", type=float, default=300.0)
    parser.add_argument("--curve", default="DNV-D-seawater-cp")
    parser.add_argument("--stress-per-newton", type=float, default=2e-4, help="MPa per N of horizontal force per tether")
    args = parser.parse_args(argv)

    import numpy as np

    import tlp_ti
    from tlp_ti.reliability.fatigue import fatigue_damage, sn_curve

    try:
        curve = sn_curve(args.curve)
        if args.realizations < 1:
            raise tlp_ti.ParameterError("--realizations", args.realizations, "an integer >= 1")
        tlp_ti.init()
        base = tlp_ti.paper_case(
            **{"sea.spectrum": "jonswap", "sea.significant_height": 12.0, "sea.peak_period": 14.0, "solver.node_spacing": 10.0}
        )
        cases = [
            base.with_values({"tether.length": length, "sea.water_depth": length + 35.0, "sea.realization": r})
            for length in args.lengths
            for r in range(args.realizations)
        ]
        counted = tlp_ti.simulate(
            cases, duration=args.spinup + args.duration, history_interval=0.5, history=False, spinup=args.spinup, fatigue=True
        )
        damage = fatigue_damage(counted, curve, stress_per_newton=args.stress_per_newton)
    except tlp_ti.ParameterError as error:
        print(f"connection_fatigue: error: {error}", file=sys.stderr)
        return 2
    output = Path(args.output)
    output.mkdir(parents=True, exist_ok=True)
    keep = [name for name in counted.data_vars if "cycles" in name or "equivalent" in name or name.endswith("status")]
    tlp_ti.write_netcdf(counted[keep].merge(damage), output / "connection_fatigue.nc")

    shape = (len(args.lengths), args.realizations)
    print(f"| tether length (m) | S_eq curved / straight, m = 3 | m = 5 | Miner's sum curved / straight ({curve.name}) | cycles per hour curved, straight |")
    print("| --- | --- | --- | --- | --- |")
    hours = args.duration / 3600.0
    for index, length in enumerate(args.lengths):
        ratios = []
        for m in (3.0, 5.0):
            s = counted.top_slope_equivalent_range.sel(wohler_exponent=m)
            ratios.append((s.sel(model="curved") / s.sel(model="straight")).values.reshape(shape)[index].mean())
        d = (damage.fatigue_damage.sel(model="curved") / damage.fatigue_damage.sel(model="straight")).values.reshape(shape)[index]
        cycles = (counted.full_cycles + 0.5 * counted.half_cycles).values.reshape(*shape, -1)[index].mean(axis=0) / hours
        print(f"| {length:g} | {ratios[0]:.2f} | {ratios[1]:.2f} | {d.mean():.3g} [{d.min():.3g}, {d.max():.3g}] | {cycles[0]:.0f}, {cycles[1]:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
