"""Print what identification and the residual model recover of the book's real vehicle.

Run ``python -m quad2d.reality._demo`` (about half a minute on one core).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from . import fit_residual, identify, nominal_vehicle, real_vehicle, record_logs, validate_residual


def main(n_flights: int = 4, duration: float = 10.0, dt: float = 0.005) -> None:
    """Fly the real vehicle, identify it from true states and from its sensors, fit and check a residual."""
    truth = real_vehicle()
    train = record_logs(truth, n_flights, duration, seed=1, dt=dt)
    held_out = record_logs(truth, 2, duration, seed=2, dt=dt)
    print(f"real vehicle, {n_flights} flights of {duration:g} s at dt = {dt:g} s (2 more held out)")
    for source in ("true", "measured"):
        fit = identify(train, mass=truth.params.m, source=source, n_bootstrap=5 if source == "measured" else 0)
        print(f"\nsource = {source!r}: residual sd (y,z) {fit.sigma[0]:.3g} m/s^2, phi {fit.sigma[1]:.3g} rad/s^2")
        for name, (est, sd, true, z) in fit.compare(truth, dt=dt, duration=duration).items():
            boot = "" if fit.bootstrap_sd is None else f"  bootstrap sd {fit.bootstrap_sd[name]:.3g}"
            print(f"  {name:10s} {est:.5g} +- {sd:.2g}  truth {true:.5g}  z {z:+.1f}{boot}")
        model = fit_residual(train, fit.vehicle)
        val = validate_residual(model, held_out, fit.vehicle, horizon=0.5)
        print(f"  residual: held-out R^2 (y, z, phi) {np.round(val.r2, 3).tolist()}")
        print(f"  one-step velocity error {val.one_step[0]:.2e} -> {val.one_step[1]:.2e} m/s; "
              f"0.5 s open-loop position error {val.multi_step[0]:.3f} -> {val.multi_step[1]:.3f} m "
              f"({val.n_windows} windows)")
        real = held_out[0]
        gaps = []
        for vehicle in (nominal_vehicle(), fit.vehicle, dataclasses.replace(fit.vehicle, residual=model)):
            replay = record_logs(vehicle, 1, duration, seed=2, dt=dt)[0]
            gaps.append(float(np.sqrt(np.mean(np.sum((replay.x[:, :2] - real.x[:, :2]) ** 2, axis=1)))))
        print(f"  closed-loop replay of a held-out flight, RMS position gap: nominal {gaps[0]:.4f} m, "
              f"identified {gaps[1]:.4f} m, identified + residual {gaps[2]:.4f} m")


if __name__ == "__main__":
    main()
