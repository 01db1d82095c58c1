"""quad2d.reality: identification recovers the truth within its uncertainty; the residual model closes the rest."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from quad2d import Params
from quad2d.actuators import Actuators
from quad2d.sensors import Sensors
from quad2d.reality import (ResidualModel, Vehicle, fit_residual, fly, identify, nominal_vehicle, real_vehicle,
                            record_logs, validate_residual)
from quad2d.reality.identify import flown_inputs, savgol_kernels
from quad2d.reality.residual import FEATURES, features, predict_open_loop, residual_data

P = Params.realistic()
DT = 0.01
#: A vehicle inside the nominal model's class: every parameter the fit estimates is off nominal, nothing else.
IN_CLASS = Vehicle(dataclasses.replace(P, m=0.5, I=0.0041, F_max=7.4, drag=0.05, lag=0.03), delay=0.02)
FITTED = ("F_max", "drag", "I", "lag", "com_offset")


@pytest.fixture(scope="module")
def in_class_logs():
    return record_logs(IN_CLASS, n_flights=4, duration=6.0, seed=11, dt=DT)


@pytest.fixture(scope="module")
def in_class_fit(in_class_logs):
    return identify(in_class_logs, mass=IN_CLASS.params.m, seed=1)


# -- the pieces -------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("lag, delay", [(0.0, 0.0), (0.03, 0.0), (0.0, 0.03), (0.025, 0.02), (0.05, 0.013)])
def test_flown_inputs_are_the_actuators_of_simulate(lag, delay):
    rng = np.random.default_rng(0)
    u = rng.uniform(0, 7, (60, 2))
    actuators = Actuators(delay, lag, 0.0)
    expected = np.array([actuators.applied(k * DT, (k + 1) * DT, u[k]) for k in range(60)])
    steps = int(np.ceil(delay / DT - 1e-9))
    assert np.max(np.abs(flown_inputs(u, DT, lag, steps) - expected)) < 1e-12
    many = flown_inputs(u, DT, [0.0, lag, 0.07], steps)
    assert many.shape == (3, 60, 2) and np.max(np.abs(many[1] - expected)) < 1e-12


def test_savgol_kernels_are_exact_on_cubics():
    c = savgol_kernels(6, 0.02)
    s = 0.02 * np.arange(-6, 7)
    x = 2.0 - 0.5 * s + 4.0 * s**2 + 3.0 * s**3
    assert np.allclose(c @ x, [2.0, -0.5, 8.0], atol=1e-9)


# -- identification -----------------------------------------------------------------------------------------------

def test_identification_recovers_an_in_class_vehicle_within_its_uncertainty(in_class_fit):
    rows = in_class_fit.compare(IN_CLASS, dt=DT)
    for name in FITTED:
        est, sd, true, z = rows[name]
        assert sd > 0 and abs(z) < 4, (name, est, sd, true)
    assert rows["delay"][0] == pytest.approx(0.02, abs=1e-12)  # whole steps, exact
    assert in_class_fit.delay_margin > 10  # the neighbouring delays fit clearly worse
    v = in_class_fit.vehicle
    assert v.params.m == IN_CLASS.params.m and v.delay == pytest.approx(0.02)
    assert v.params.lag == pytest.approx(in_class_fit.estimates["lag"])
    # the fit's residual sd is the noise it was given (0.2 m/s^2, 2 rad/s^2), within 5 %
    assert np.allclose(in_class_fit.sigma, [0.2, 2.0], rtol=0.05)


def test_identification_z_scores_over_several_seeds_look_standard_normal():
    z = []
    for seed in range(5):
        logs = record_logs(IN_CLASS, n_flights=2, duration=5.0, seed=100 + seed, dt=DT)
        rows = identify(logs, mass=IN_CLASS.params.m, seed=seed).compare(IN_CLASS, dt=DT)
        z.append([rows[name][3] for name in FITTED])
    z = np.array(z)
    assert np.all(np.abs(z) < 4)
    # 25 z-scores: their RMS is ~1 when the standard errors are right (chi-square band 0.5-1.6)
    rms = float(np.sqrt(np.mean(z**2)))
    assert 0.4 < rms < 1.8, rms


def test_standard_errors_shrink_with_more_flights(in_class_logs, in_class_fit):
    one = identify(in_class_logs[:1], mass=IN_CLASS.params.m, seed=1)
    for name in FITTED:  # four flights: about half the standard error of one
        assert in_class_fit.standard_errors[name] < 0.75 * one.standard_errors[name], name


def test_only_ratios_are_identifiable_so_a_wrong_mass_scales_the_estimates(in_class_logs, in_class_fit):
    wrong = identify(in_class_logs, mass=2 * IN_CLASS.params.m, seed=1)
    for name in ("F_max", "drag", "I"):
        assert wrong.estimates[name] == pytest.approx(2 * in_class_fit.estimates[name], rel=1e-9)
    for name in ("lag", "com_offset", "delay"):
        assert wrong.estimates[name] == pytest.approx(in_class_fit.estimates[name], rel=1e-9, abs=1e-15)


def test_identification_from_the_sensors_alone_is_close_and_the_bootstrap_reports_its_spread():
    sensors = Sensors(sigma_position=0.005, sigma_angle=0.01, sigma_rate=0.02, gyro_bias=0.03, bias_walk=1e-4)
    truth = dataclasses.replace(IN_CLASS, sensors=sensors)
    logs = record_logs(truth, n_flights=3, duration=5.0, seed=21, dt=0.005)
    fit = identify(logs, mass=truth.params.m, source="measured", n_bootstrap=2, seed=2, max_delay=0.03)
    rows = fit.compare(truth, dt=0.005)
    for name, tolerance in (("F_max", 0.01), ("drag", 0.25), ("I", 0.05), ("lag", 0.1)):
        est, _, true, _ = rows[name]
        assert abs(est - true) < tolerance * true, (name, est, true)
    assert rows["delay"][0] == pytest.approx(rows["delay"][2])
    assert set(fit.bootstrap_sd) == {*FITTED, "delay"}
    assert all(np.isfinite(v) and v >= 0 for v in fit.bootstrap_sd.values())


def test_the_real_vehicle_is_identified_as_far_as_the_nominal_model_reaches():
    truth = real_vehicle()
    logs = record_logs(truth, n_flights=2, duration=6.0, seed=3, dt=DT)
    fit = identify(logs, mass=truth.params.m, seed=0)
    rows = fit.compare(truth, dt=DT, duration=6.0)
    assert rows["delay"][0] == pytest.approx(rows["delay"][2])
    assert abs(rows["F_max"][0] - rows["F_max"][2]) < 0.01 * rows["F_max"][2]  # thrust as it acts on average
    assert abs(rows["I"][0] - rows["I"][2]) < 0.05 * rows["I"][2]
    assert abs(rows["lag"][0] - rows["lag"][2]) < 0.15 * rows["lag"][2]
    assert abs(rows["com_offset"][0] - rows["com_offset"][2]) < 0.05 * abs(rows["com_offset"][2])
    # quadratic drag is outside the model: the linear coefficient absorbs it, and comes out higher
    assert fit.estimates["drag"] > truth.params.drag


@pytest.mark.parametrize("kwargs, match", [
    (dict(logs=[]), "FlightLog"),
    (dict(mass=0.0), "mass"),
    (dict(mass=float("nan")), "mass"),
    (dict(source="imu"), "source"),
    (dict(source="measured"), "measurements"),
    (dict(accel_noise=(0.1, -1.0)), "accel_noise"),
    (dict(lag_grid=[0.0, 0.01]), "lag_grid"),
    (dict(max_delay=-0.1), "max_delay"),
    (dict(n_bootstrap=-1), "n_bootstrap"),
    (dict(window=0.0), "window"),
])
def test_identify_refuses_bad_arguments(kwargs, match):
    log = fly(Vehicle(P), [5.0, 0.0], 0.2, DT)
    args = dict(logs=[log], mass=P.m)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        identify(**args)


# -- the residual model ----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def real_setup():
    truth = real_vehicle()
    train = record_logs(truth, n_flights=3, duration=6.0, seed=7, dt=DT)
    held_out = record_logs(truth, n_flights=2, duration=6.0, seed=8, dt=DT)
    fit = identify(train, mass=truth.params.m, seed=0)
    model = fit_residual(train, fit.vehicle)
    return truth, train, held_out, fit, model


def test_the_residual_model_explains_held_out_flights_and_improves_predictions(real_setup):
    _, _, held_out, fit, model = real_setup
    val = validate_residual(model, held_out, fit.vehicle, horizon=0.5)
    assert np.all(val.r2 > 0.0), val.r2  # every axis better than the mean error
    assert np.all(val.r2[1:] > 0.5), val.r2  # z and phi: unequal rotors, offset centre of mass, sag
    assert val.one_step[1] < val.one_step[0]
    assert val.multi_step[1] < 0.5 * val.multi_step[0], val.multi_step
    assert val.n_windows == 2 * 12 and val.horizon == pytest.approx(0.5)


def test_the_identified_vehicle_with_its_residual_replays_a_closed_loop_flight_of_the_real_one(real_setup):
    # the same identification flight (same law, same multisine) flown by the models and by the real vehicle
    _, _, held_out, fit, model = real_setup
    real = held_out[0]

    def gap(vehicle):
        replay = record_logs(vehicle, 1, duration=6.0, seed=8, dt=DT)[0]
        return float(np.sqrt(np.mean(np.sum((replay.x[:, :2] - real.x[:, :2]) ** 2, axis=1))))

    nominal, identified = gap(nominal_vehicle()), gap(fit.vehicle)
    closed = gap(dataclasses.replace(fit.vehicle, residual=model))
    assert closed < 0.2 * min(nominal, identified), (nominal, identified, closed)


def test_a_residual_in_the_feature_space_is_recovered_exactly():
    # the truth is the nominal model plus a residual linear in the features: the fit (no noise, no ridge)
    # finds its coefficients up to the O(dt^2) of the midpoint rule
    W = np.zeros((3, len(FEATURES)))
    W[0, FEATURES.index("|v| y_dot")] = -0.4
    W[1, FEATURES.index("u1 cos(phi)")] = 0.1
    W[2, FEATURES.index("u1")] = -1.5
    W[2, 0] = 2.0
    truth = Vehicle(P, residual=lambda X, u: W @ features(X, u))
    logs = record_logs(truth, n_flights=2, duration=4.0, seed=1, dt=DT)
    model = fit_residual(logs, Vehicle(P), ridge=0.0, accel_noise=None)
    X, u, _ = residual_data(logs, Vehicle(P))
    assert np.max(np.abs(model(X, u) - W @ features(X, u))) < 1e-3


def test_the_residual_model_flies_as_a_vehicle_residual(real_setup):
    _, _, held_out, fit, model = real_setup
    X = held_out[0].x[:50].T
    u = held_out[0].u_real[:50].T
    assert np.array_equal(model(X, u), model(X.copy(), u.copy()))  # deterministic
    v = Vehicle(fit.vehicle.params, delay=fit.vehicle.delay, residual=model)
    log = fly(v, [P.m * P.g, 0.0], 0.2, DT, x0=[0, 1, 0, 0, 0, 0])
    assert np.all(np.isfinite(log.x))
    # predict_open_loop is fly's field for such a vehicle, open loop
    U = np.repeat(log.u_real[:-1, :, None], 1, axis=2)
    pred = predict_open_loop(dataclasses.replace(v, delay=0.0), log.x[0][:, None], U, DT)
    assert np.max(np.abs(pred[:, :, 0] - log.x)) < 1e-9


@pytest.mark.parametrize("X, u", [
    (np.zeros((5, 3)), np.zeros((2, 3))),
    (np.zeros((6, 3)), np.zeros((2, 4))),
    (np.full((6, 3), np.nan), np.zeros((2, 3))),
    (np.zeros(6), np.zeros(2)),
])
def test_the_residual_model_refuses_malformed_inputs(X, u):
    model = ResidualModel(np.zeros(10), np.ones(10), np.zeros((3, 10)), 0.0)
    with pytest.raises(ValueError):
        model(X, u)


def test_fit_residual_and_validation_refuse_bad_arguments(real_setup):
    _, train, _, fit, model = real_setup
    with pytest.raises(ValueError, match="ridge"):
        fit_residual(train, fit.vehicle, ridge=-1.0)
    with pytest.raises(ValueError, match="Vehicle"):
        fit_residual(train, P)
    with pytest.raises(ValueError, match="FlightLog"):
        fit_residual([], fit.vehicle)
    with pytest.raises(ValueError, match="horizon"):
        validate_residual(model, train, fit.vehicle, horizon=0.0)
    with pytest.raises(ValueError, match="ResidualModel"):
        validate_residual(lambda X, u: X[:3], train, fit.vehicle)
    with pytest.raises(ValueError, match="scale"):
        ResidualModel(np.zeros(10), np.zeros(10), np.zeros((3, 10)), 0.0)


# -- the lag and the delay over many airframes -----------------------------------------------------------------------

def _capstone_fit(seed, **kwargs):
    """The capstone's recording: two 4 s flights of record_logs (seed 1, dt 0.01), fitted with the mass."""
    truth = real_vehicle(seed=seed)
    logs = record_logs(truth, n_flights=2, duration=4.0, seed=1, dt=0.01)
    return truth, identify(logs, mass=truth.params.m, **kwargs)


def test_the_delay_is_chosen_on_refined_lags_so_the_lag_grid_does_not_decide_it():
    # airframe 2: the 5 ms grid's point nearest the lag valley's floor is nearer for one step too
    # much delay (and a shorter lag) than for the true delay; choosing the delay on the grid costs
    # gave a lag 71 standard errors off.  A grid twice as fine must give the same fit.
    truth, fit = _capstone_fit(2)
    _, fine = _capstone_fit(2, lag_grid=np.arange(0.0, 0.1 + 1e-12, 0.0025))
    assert fit.estimates["delay"] == fine.estimates["delay"] == pytest.approx(0.03)
    assert abs(fit.estimates["lag"] - fine.estimates["lag"]) < 0.1 * fit.standard_errors["lag"]
    est, sd, true, z = fit.compare(truth, dt=0.01, duration=4.0)["lag"]
    assert abs(z) < 4, (est, sd, true)


def test_lag_within_its_uncertainty_over_airframes_with_a_chi_square_spread():
    zs = []
    for seed in range(10):
        truth, fit = _capstone_fit(seed)
        rows = fit.compare(truth, dt=0.01, duration=4.0)
        est, sd, true, z = rows["lag"]
        assert abs(z) < 4, (seed, est, sd, true)
        # a whole step of delay trades against the lag: where the neighbouring delay fits nearly as
        # well (small margin) it may be chosen, and the lag's standard error then carries the trade-off
        step_off = round(abs(rows["delay"][0] - rows["delay"][2]) / 0.01)
        assert step_off == 0 or (step_off == 1 and fit.delay_margin < 2), (seed, rows["delay"], fit.delay_margin)
        zs.append(z)
    # sum of z^2 over 10 seeds against chi-square(10): inside its 0.1 % - 99.9 % band
    assert 1.48 < float(np.sum(np.square(zs))) < 29.6, zs
