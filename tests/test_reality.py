"""quad2d.reality: the reference physics of a Vehicle (fly), the hidden real vehicle, flight logs and their files."""

from __future__ import annotations

import dataclasses
import math
import zipfile

import numpy as np
import pytest

from quad2d import Params, simulate
from quad2d.sensors import Sensors
from quad2d.control import LQR
from quad2d.reality import (Excitation, FlightLog, Vehicle, fly, load_logs, nominal_vehicle, real_vehicle,
                            record_logs, save_logs)
from quad2d.reality.hidden import DEFAULT_SEED, RANGES

P = Params.realistic()


def _grid(duration, dt):
    return np.arange(int(round(duration / dt)) + 1) * dt


# -- fly against simulate ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("drag", [0.0, 0.07])
def test_fly_with_every_effect_off_is_simulate_rk4(drag):
    p = dataclasses.replace(P, drag=drag)
    lqr = LQR(P, target=(0.5, 1.2))
    x0 = [0.0, 0.8, 0.2, 0.3, -0.1, 0.5]
    log = fly(Vehicle(p), lqr, 2.0, 0.005, x0)
    traj = simulate(x0, lqr, _grid(2.0, 0.005), p, method="rk4")
    assert np.max(np.abs(log.x - traj.x)) < 1e-12
    assert np.max(np.abs(log.u_real - traj.u)) < 1e-12
    # a table (beyond the rotor limits in places: both clip alike)
    rng = np.random.default_rng(0)
    table = np.c_[P.m * P.g + rng.normal(0, 3.0, 201), rng.normal(0, 0.3, 201)]
    log = fly(Vehicle(p), table, 1.0, 0.005, x0)
    traj = simulate(x0, table, _grid(1.0, 0.005), p, method="rk4")
    assert np.max(np.abs(log.x - traj.x)) < 1e-12
    assert np.max(np.abs(log.u - traj.u)) < 1e-12  # no actuators: commanded = applied


@pytest.mark.parametrize("lag, delay", [(0.03, 0.0), (0.0, 0.012), (0.04, 0.02), (0.025, 0.0125)])
def test_fly_with_lag_and_delay_is_simulate_with_delay_and_lag(lag, delay):
    p = dataclasses.replace(P, lag=lag, drag=0.03)
    lqr = LQR(P, target=(0.0, 1.0))
    x0 = [0.3, 0.7, -0.1, 0.0, 0.2, 0.0]
    log = fly(Vehicle(p, delay=delay), lqr, 1.5, 0.005, x0)
    traj = simulate(x0, lqr, _grid(1.5, 0.005), p, method="rk4", delay=delay)
    assert np.max(np.abs(log.x - traj.x)) < 1e-12
    assert np.max(np.abs(log.u_real - traj.u)) < 1e-12


# -- closed forms of each effect ------------------------------------------------------------------------------

def test_equal_thrust_gains_scale_the_climb_exactly():
    gain, u1 = 1.03, 6.0
    log = fly(Vehicle(P, thrust_gain=(gain, gain)), [u1, 0.0], 0.5, 0.01)
    t = log.t
    assert np.allclose(log.x[:, 1], 0.5 * (gain * u1 / P.m - P.g) * t**2, rtol=0, atol=1e-12)
    assert np.allclose(log.u_real[:, 0], gain * u1, rtol=0, atol=1e-12)
    assert np.all(log.x[:, [0, 2]] == 0.0)


def test_unequal_rotors_and_an_offset_centre_of_mass_give_their_torque():
    g1, g2, e = 1.02, 0.97, 0.004
    F1, F2 = 3.0, 2.5
    log = fly(Vehicle(P, thrust_gain=(g1, g2), com_offset=e), [F1 + F2, F1 - F2], 0.2, 0.01)
    u1, u2 = g1 * F1 + g2 * F2, g1 * F1 - g2 * F2
    phi_ddot = (P.l * u2 - e * u1) / P.I  # torque l u2 - e u1 with the real thrusts
    assert np.allclose(log.x[:, 2], 0.5 * phi_ddot * log.t**2, rtol=1e-12, atol=1e-12)
    assert np.allclose(log.x[:, 5], phi_ddot * log.t, rtol=1e-12, atol=1e-12)
    # the sign convention: more thrust on rotor 1 (the +y arm) turns counter-clockwise
    assert phi_ddot > 0 and log.x[-1, 2] > 0


def test_battery_sag_is_held_over_each_step_from_its_start():
    sag, u1, dt = 0.02, 5.5, 0.01
    log = fly(Vehicle(P, battery_sag=sag), [u1, 0.0], 1.0, dt)
    tk = log.t[:-1]
    acc = u1 * (1 - sag * tk) / P.m - P.g  # constant over step k
    assert np.allclose(log.x[1:, 4], np.cumsum(acc) * dt, rtol=0, atol=1e-12)
    assert np.allclose(log.u_real[:-1, 0], u1 * (1 - sag * tk), rtol=0, atol=1e-12)


def test_quadratic_drag_slows_a_horizontal_coast_as_the_closed_form():
    c, v0 = 0.3, 4.0
    # level, thrust equal to the weight, moving along y: m dv/dt = -c v^2, v = v0 / (1 + c v0 t / m)
    log = fly(Vehicle(P, drag_quadratic=c), [P.m * P.g, 0.0], 1.0, 0.001, x0=[0, 0, 0, v0, 0, 0])
    exact = v0 / (1 + c * v0 * log.t / P.m)
    assert np.max(np.abs(log.x[:, 3] - exact)) < 1e-9
    assert np.all(np.abs(log.x[:, 4]) < 1e-12)


def test_quadratic_drag_gives_the_terminal_velocity_of_a_fall():
    c = 0.5
    v_t = math.sqrt(P.m * P.g / c)
    log = fly(Vehicle(P, drag_quadratic=c), [0.0, 0.0], 2.0, 0.001)
    exact = -v_t * np.tanh(P.g * log.t / v_t)
    assert np.max(np.abs(log.x[:, 4] - exact)) < 1e-9


@pytest.mark.parametrize("r", [(0.3, -0.2, 0.0), (0.0, 0.0, 1.5)])
def test_residual_is_added_at_every_stage_with_the_real_input(r):
    seen = []

    def residual(X, u):
        seen.append((X.shape, u.copy()))
        return np.tile(np.array(r)[:, None], (1, X.shape[1]))

    gain = 1.01
    log = fly(Vehicle(P, residual=residual, thrust_gain=(gain, gain)), [P.m * P.g, 0.0], 0.3, 0.01)
    t = log.t
    assert np.allclose(log.x[:, 2], 0.5 * r[2] * t**2, atol=1e-12)
    if r[2] == 0.0:  # level: the thrust stays vertical
        assert np.allclose(log.x[:, 0], 0.5 * r[0] * t**2, atol=1e-12)
        assert np.allclose(log.x[:, 1], 0.5 * ((gain - 1) * P.g + r[1]) * t**2, atol=1e-12)
    assert len(seen) == 4 * 30  # four RK4 stages per step
    assert all(shape == (6, 1) for shape, _ in seen)
    assert np.allclose(seen[0][1][:, 0], [gain * P.m * P.g, 0.0])  # the real input, gains applied


def test_a_residual_of_the_wrong_shape_is_refused():
    with pytest.raises(ValueError, match="residual"):
        fly(Vehicle(P, residual=lambda X, u: np.zeros(3)), [5.0, 0.0], 0.1, 0.01)


# -- sensors and what the command law sees ----------------------------------------------------------------------

def test_sensors_are_recorded_seeded_and_biased():
    sensors = Sensors(sigma_position=0.01, sigma_angle=0.02, sigma_rate=0.03, gyro_bias=0.05, bias_walk=0.0)
    v = Vehicle(P, sensors=sensors)
    a = fly(v, [P.m * P.g, 0.0], 5.0, 0.005, x0=[0, 1, 0, 0, 0, 0], seed=3)
    b = fly(v, [P.m * P.g, 0.0], 5.0, 0.005, x0=[0, 1, 0, 0, 0, 0], seed=3)
    c = fly(v, [P.m * P.g, 0.0], 5.0, 0.005, x0=[0, 1, 0, 0, 0, 0], seed=4)
    assert a.measurements.shape == (1001, 4)
    assert np.array_equal(a.measurements, b.measurements) and not np.array_equal(a.measurements, c.measurements)
    error = a.measurements - a.x[:, [0, 1, 2, 5]]
    n = len(a)
    # the gyro's mean error is its bias, within 4 standard errors; each sd within a chi-square band
    assert abs(error[:, 3].mean() - 0.05) < 4 * 0.03 / math.sqrt(n)
    assert np.allclose(error.std(axis=0), sensors.sigma, rtol=0.15)
    assert fly(Vehicle(P), [5.0, 0.0], 0.1, 0.01).measurements is None


def test_the_command_law_sees_the_sensed_state_when_asked():
    sensors = Sensors(sigma_position=0.01, gyro_bias=0.1, bias_walk=0.0)
    seen = []

    def law(t, x):
        seen.append(x.copy())
        return np.array([P.m * P.g, 0.0])

    log = fly(Vehicle(P, sensors=sensors), law, 0.1, 0.01, x0=[0, 1, 0, 0, 0, 0], seed=1, observe="sensed")
    seen = np.array(seen)
    eta = log.measurements
    assert np.array_equal(seen[:, [0, 1, 2, 5]], eta)
    assert np.all(seen[0, 3:5] == 0.0)
    assert np.allclose(seen[1:, 3:5], np.diff(eta[:, :2], axis=0) / 0.01)
    seen.clear() if isinstance(seen, list) else None
    true_seen = []
    fly(Vehicle(P, sensors=sensors), lambda t, x: (true_seen.append(x.copy()), [P.m * P.g, 0.0])[1], 0.1, 0.01,
        x0=[0, 1, 0, 0, 0, 0], seed=1)
    assert np.array_equal(np.array(true_seen), log.x)


def test_a_list_of_vehicles_gives_one_log_each_as_flown_alone():
    vehicles = [Vehicle(P, com_offset=0.002), Vehicle(P, delay=0.01, sensors=Sensors())]
    logs = fly(vehicles, [5.0, 0.1], 0.2, 0.01, seed=7)
    assert isinstance(logs, list) and len(logs) == 2
    for i, (v, log) in enumerate(zip(vehicles, logs)):
        alone = fly(v, [5.0, 0.1], 0.2, 0.01, seed=7 + i)
        assert np.array_equal(alone.x, log.x)
        assert (alone.measurements is None) == (log.measurements is None)


@pytest.mark.parametrize("kwargs, match", [
    (dict(vehicle=P), "Vehicle"),
    (dict(vehicle=[]), "Vehicle"),
    (dict(duration=0.105), "whole number"),
    (dict(duration=-1.0), "duration"),
    (dict(dt=float("nan")), "dt"),
    (dict(x0=[0, 0, 0]), "x0"),
    (dict(x0=[0, 0, float("inf"), 0, 0, 0]), "x0"),
    (dict(command=np.zeros((5, 2))), "command table"),
    (dict(command=lambda t, x: [np.nan, 0.0]), "command law"),
    (dict(command=lambda t, x: [1.0, 0.0, 0.0]), "command law"),
    (dict(observe="estimate"), "observe"),
    (dict(seed=-1), "seed"),
])
def test_fly_refuses_bad_arguments(kwargs, match):
    args = dict(vehicle=Vehicle(P), command=[5.0, 0.0], duration=0.1, dt=0.01)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        fly(**args)


def test_a_flight_log_checks_its_arrays():
    t = np.arange(3) * 0.01
    with pytest.raises(ValueError, match="x"):
        FlightLog(t=t, x=np.zeros((2, 6)), u=np.zeros((3, 2)), measurements=None, dt=0.01)
    with pytest.raises(ValueError, match="grid"):
        FlightLog(t=np.array([0.0, 0.01, 0.03]), x=np.zeros((3, 6)), u=np.zeros((3, 2)), measurements=None, dt=0.01)
    with pytest.raises(ValueError, match="non-finite"):
        FlightLog(t=t, x=np.full((3, 6), np.nan), u=np.zeros((3, 2)), measurements=None, dt=0.01)


# -- the hidden real vehicle ------------------------------------------------------------------------------------

def test_the_real_vehicle_is_one_fixed_draw_within_the_documented_ranges():
    assert real_vehicle() == real_vehicle(DEFAULT_SEED)
    assert real_vehicle(1) != real_vehicle(2)
    for seed in (None, 0, 1, 2, 3):
        v = real_vehicle(seed)
        p = v.params
        for name, nominal in (("m", P.m), ("I", P.I), ("F_max", P.F_max)):
            _, low, high = RANGES[name]
            assert low * nominal <= getattr(p, name) <= high * nominal
        checks = {"drag": p.drag, "lag": p.lag, "drag_quadratic": v.drag_quadratic, "com_offset": v.com_offset,
                  "delay": v.delay, "battery_sag": v.battery_sag,
                  "gyro_bias_magnitude": abs(v.sensors.gyro_bias)}
        for name, value in checks.items():
            _, low, high = RANGES[name]
            assert low <= value <= high, name
        assert all(RANGES["thrust_gain"][1] <= g <= RANGES["thrust_gain"][2] for g in v.thrust_gain)
        assert (p.l, p.g) == (P.l, P.g) and not v.is_nominal and v.residual is None


def test_the_nominal_vehicle_is_the_environments_model_with_everything_off():
    v = nominal_vehicle()
    assert v.is_nominal and v.params == Params.realistic()


@pytest.mark.parametrize("seed", [-1, 1.5, True, "0"])
def test_real_vehicle_refuses_a_bad_seed(seed):
    with pytest.raises(ValueError, match="seed"):
        real_vehicle(seed)


# -- flight logs ------------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def real_logs():
    return record_logs(real_vehicle(), n_flights=2, duration=6.0, seed=5, dt=0.01)


def test_identification_flights_stay_in_the_arena_and_excite_the_vehicle(real_logs):
    for log in real_logs:
        x = log.x
        assert np.all(np.abs(x[:, 0]) < 3.0) and np.all((x[:, 1] > 0.5) & (x[:, 1] < 4.0))
        assert np.all(np.abs(x[:, 2]) < 0.5)
        F = log.thrusts
        assert np.all(F >= 0.0) and np.all(F <= P.F_max + 1e-12)  # commands in nominal newtons
        assert np.std(log.u[:, 0]) > 0.02 * P.m * P.g and np.std(log.u[:, 1]) > 0.002 * P.m * P.g
        assert np.max(np.abs(x[:, 3])) > 0.5  # enough speed to see drag
        assert log.measurements is not None
    assert not np.array_equal(real_logs[0].u, real_logs[1].u)  # each flight its own multisine


def test_logs_carry_the_commands_the_flight_computer_sent():
    # a rotor limit 10 % above nominal: same commands (fractions of it), 10 % more thrust
    big = Vehicle(dataclasses.replace(P, F_max=1.1 * P.F_max))
    a = record_logs(Vehicle(P), 1, duration=0.5, seed=2, dt=0.01)[0]
    b = record_logs(big, 1, duration=0.5, seed=2, dt=0.01)[0]
    assert np.allclose(a.u[0], b.u[0], rtol=1e-12)
    assert np.allclose(b.u_real[0], 1.1 * a.u_real[0], rtol=1e-12)


def test_logs_survive_a_round_trip_through_a_file(real_logs, tmp_path):
    path = tmp_path / "logs.npz"
    save_logs(path, real_logs)
    back = load_logs(path)
    assert len(back) == len(real_logs)
    for a, b in zip(real_logs, back):
        assert a.dt == b.dt
        for name in ("t", "x", "u", "measurements", "u_real"):
            assert np.array_equal(getattr(a, name), getattr(b, name))


def test_load_logs_respects_its_caps(real_logs, tmp_path):
    path = tmp_path / "logs.npz"
    save_logs(path, real_logs)
    with pytest.raises(ValueError, match="max_samples"):
        load_logs(path, max_samples=100)
    with pytest.raises(ValueError, match="flights"):
        load_logs(path, max_flights=1)
    for bad in (dict(max_samples=1), dict(max_flights=True), dict(max_flights=0), dict(max_samples=2.5)):
        with pytest.raises(ValueError, match="must be an integer"):
            load_logs(path, **bad)


def _npz(path, members: dict):
    with zipfile.ZipFile(path, "w") as z:
        for name, raw in members.items():
            z.writestr(name, raw)


def _npy_header(shape, descr="<f8") -> bytes:
    header = {"descr": descr, "fortran_order": False, "shape": shape}
    import io
    f = io.BytesIO()
    np.lib.format.write_array_header_1_0(f, header)
    return f.getvalue()


def test_load_logs_refuses_pickles_huge_headers_and_strangers(tmp_path):
    pickled = tmp_path / "pickle.npz"
    np.savez(pickled, format=np.array(1), n_flights=np.array(1), t_0=np.array([object(), object()]))
    with pytest.raises(ValueError, match="dtype"):
        load_logs(pickled)
    huge = tmp_path / "huge.npz"  # a header claiming 48 TB, with no data: refused from the header alone
    _npz(huge, {"format.npy": _npy_header((), "<i8") + np.int64(1).tobytes(),
                "x_0.npy": _npy_header((10**12, 6))})
    with pytest.raises(ValueError, match="too large"):
        load_logs(huge)
    stranger = tmp_path / "stranger.npz"
    _npz(stranger, {"readme.txt": b"hello"})
    with pytest.raises(ValueError, match="not a .npy"):
        load_logs(stranger)
    text = tmp_path / "text.npz"
    text.write_text("not a zip")
    with pytest.raises(ValueError, match="not a readable"):
        load_logs(text)
    missing = tmp_path / "missing.npz"
    np.savez(missing, format=np.array(1), n_flights=np.array(1), t_0=np.zeros(3))
    with pytest.raises(ValueError):
        load_logs(missing)
    wrong = tmp_path / "wrong.npz"
    np.savez(wrong, format=np.array(1), n_flights=np.array(1), t_0=np.arange(3) * 0.01, dt_0=np.array(0.01),
             x_0=np.zeros((3, 5)), u_0=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="shape"):
        load_logs(wrong)


@pytest.mark.parametrize("kwargs, match", [
    (dict(vehicle=P), "Vehicle"),
    (dict(n_flights=0), "n_flights"),
    (dict(n_flights=2.0), "n_flights"),
    (dict(seed=-3), "seed"),
    (dict(duration=0.0), "duration"),
])
def test_record_logs_refuses_bad_arguments(kwargs, match):
    args = dict(vehicle=Vehicle(P), n_flights=1, duration=0.1, seed=0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        record_logs(**args)


@pytest.mark.parametrize("kwargs, match", [
    (dict(seed=-1), "seed"),
    (dict(amplitude=(0.1,)), "amplitude"),
    (dict(band=(2.0, 1.0)), "band"),
    (dict(n_sines=0), "n_sines"),
    (dict(reference=(1.0, 2.0)), "reference"),
])
def test_excitation_refuses_bad_arguments(kwargs, match):
    args = dict(params=P, seed=0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        Excitation(**args)


def test_save_logs_refuses_what_is_not_a_list_of_logs(tmp_path):
    with pytest.raises(ValueError, match="FlightLog"):
        save_logs(tmp_path / "x.npz", [])
    with pytest.raises(ValueError, match="FlightLog"):
        save_logs(tmp_path / "x.npz", [np.zeros(3)])


def test_the_excitation_is_nominal_lqr_on_the_figure_plus_a_multisine_written_out():
    """Excitation against its formula written out here: the figure, the multisine of the seed's phases, the LQR."""
    law = Excitation(P, seed=7, amplitude=(0.2, 0.02), band=(0.5, 3.0), n_sines=5,
                     reference=(1.0, 0.8, 1.5, 0.4, 1.1))
    omega = 2 * np.pi * np.geomspace(0.5, 3.0, 5)
    phases = np.random.default_rng(7).uniform(0.0, 2 * np.pi, (2, 5))
    weight = P.m * P.g
    lqr = LQR(P)
    for t in np.linspace(0.0, 9.0, 37):
        x_ref = np.array([math.sin(0.8 * t), 1.5 + 0.4 * math.sin(1.1 * t), 0.0,
                          0.8 * math.cos(0.8 * t), 0.44 * math.cos(1.1 * t), 0.0])
        sines = np.array([0.2, 0.02]) * weight / 5 * np.sin(omega * t + phases).sum(axis=1)
        signals = law.signals(t)
        np.testing.assert_allclose(signals[0], x_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(signals[1], sines, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(law.reference_state(t), signals[0])
        np.testing.assert_array_equal(law.multisine(t), signals[1])
        x = x_ref + np.array([0.1, -0.2, 0.3 + 2 * np.pi, 0.0, 0.1, -0.2])  # a full turn off: the same attitude
        error = np.array([0.1, -0.2, 0.3, 0.0, 0.1, -0.2])
        np.testing.assert_allclose(law(t, x), lqr.u_hover - lqr.K @ error + sines, rtol=0, atol=1e-9)
