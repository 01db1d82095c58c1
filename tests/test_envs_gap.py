"""The environments' imperfections: rotor lag, transport delay, noisy sensors, the Kalman estimate, a real vehicle."""

from __future__ import annotations

import dataclasses
import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from scipy.stats import chi2

import quad2d.envs
from quad2d import Params, simulate
from quad2d.envs.hover import TARGET
from quad2d.envs.imperfections import delay_steps
from quad2d.reality import Vehicle
from quad2d.sensors import Sensors

P = Params.realistic()
HOVER = P.m * P.g / P.F_max - 1.0  # each rotor's command (rotors mode) for hover
LEVEL = np.array([TARGET[0], TARGET[1], 0.0, 0.0, 0.0, 0.0])


def _residual(X, u):
    """A small smooth residual model: accelerations from the velocities and the thrust."""
    return np.stack([0.02 * X[4] - 0.01 * X[3], -0.03 * X[3] + 1e-3 * u[0], 0.05 * u[1]])


REAL = Vehicle(dataclasses.replace(P, lag=0.03), thrust_gain=(1.03, 0.97), com_offset=0.004, drag_quadratic=0.05,
               battery_sag=0.01, delay=0.02, residual=_residual, sensors=Sensors(sigma_position=0.01))

OPTIONS = [
    pytest.param({"lag": 0.05}, id="lag"),
    pytest.param({"delay": 0.03}, id="delay"),
    pytest.param({"lag": (0.01, 0.1), "delay": (0.0, 0.05)}, id="lag-delay-ranges"),
    pytest.param({"sensor_noise": 1.0}, id="noise"),
    pytest.param({"sensor_noise": Sensors(sigma_rate=0.05, bias_sigma=0.01)}, id="sensors"),
    pytest.param({"sensor_noise": (0.5, 2.0), "observation": "estimate"}, id="estimate-range"),
    pytest.param({"reality": REAL}, id="reality"),
    pytest.param({"reality": REAL, "observation": "estimate", "domain_randomisation": True, "gusts": True},
                 id="reality-estimate-dr-gusts"),
    pytest.param({"lag": (0.01, 0.1), "delay": (0.0, 0.05), "sensor_noise": (0.2, 3.0), "action_mode": "rate",
                  "gusts": True, "domain_randomisation": True}, id="all-ranges-rate"),
]


def _single(env_id="quad2d/Hover-v0", **kw):
    return gym.make(env_id, **kw).unwrapped


def _vector(n, env_id="quad2d/Hover-v0", **kw):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw).unwrapped


def _rotor_input(actions, F_max):
    """``[u1, u2]`` (N) of rotor-mode actions (k, 2), as the env maps them."""
    F1, F2 = (actions[:, 0] + 1.0) * (0.5 * F_max), (actions[:, 1] + 1.0) * (0.5 * F_max)
    return np.stack([F1 + F2, F1 - F2], axis=-1)


# -- lag and delay ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("tau, delay", [(0.05, 0.0), (0.0, 0.03), (0.04, 0.025), (0.2, 0.06)])
def test_lag_and_delay_fly_as_simulate_with_the_actuators(tau, delay):
    """The env equals quad2d.simulate with Params(lag=tau) and delay=d on the same inputs (RK4, same dt)."""
    dt, substeps, steps = 0.01, 2, 60
    env = _single(lag=tau, delay=delay, dt=dt, substeps=substeps)
    env.reset(seed=1, options={"state": LEVEL})
    actions = HOVER + np.random.default_rng(2).uniform(-0.2, 0.2, (steps, 2))
    states = [env.state]
    for a in actions:
        env.step(a)
        states.append(env.state)
    t = dt * np.arange(steps * substeps + 1)
    table = np.repeat(_rotor_input(actions, P.F_max), substeps, axis=0)
    table = np.vstack([table, table[-1:]])
    run = simulate(LEVEL, table, t, dataclasses.replace(P, lag=tau), method="rk4", delay=delay)
    assert np.max(np.abs(np.array(states) - run.x[::substeps])) < 1e-12


def test_lagged_thrust_follows_the_first_order_step_response():
    tau, dt = 0.05, 0.01
    env = _single(lag=tau, dt=dt, substeps=1)
    env.reset(seed=0, options={"state": LEVEL})
    low, high = HOVER - 0.3, HOVER + 0.3
    F_low, F_high = (low + 1.0) * 0.5 * P.F_max, (high + 1.0) * 0.5 * P.F_max
    env.step(np.array([low, low]))  # the rotors start at the first command
    assert np.all(env.batch.thrust == F_low)
    mean = tau / dt * (1.0 - math.exp(-dt / tau))  # the exact average of the exponential over one step
    for k in range(1, 40):
        env.step(np.array([high, high]))
        closed = F_high + (F_low - F_high) * math.exp(-k * dt / tau)  # 1 - exp(-t / tau) of the step
        assert env.batch.thrust == pytest.approx(np.full((1, 2), closed), rel=1e-12, abs=1e-12)
        flown = F_high + (F_low - F_high) * math.exp(-(k - 1) * dt / tau) * mean
        assert env.batch.rotor_thrust == pytest.approx(np.full((1, 2), flown), rel=1e-12, abs=1e-12)
    assert env.episode_lag == tau


@pytest.mark.parametrize("delay, steps", [(0.03, 3), (0.025, 3), (0.0101, 2), (0.06, 6)])
def test_delay_shifts_the_rotors_by_whole_physics_steps(delay, steps):
    env = _single(delay=delay, dt=0.01, substeps=1)
    env.reset(seed=0, options={"state": LEVEL})
    assert env.episode_delay_steps == steps == delay_steps(delay, 0.01)
    actions = HOVER + np.random.default_rng(3).uniform(-0.3, 0.3, (30, 2))
    commands = _rotor_input(actions, P.F_max)
    for n, a in enumerate(actions):
        env.step(a)
        assert np.array_equal(env.batch.u[0], commands[max(n - steps, 0)])
    # the response shifted: the undelayed env fed the first action `steps` more times flies the same
    plain = _single(dt=0.01, substeps=1)
    plain.reset(seed=0, options={"state": LEVEL})
    env.reset(seed=0, options={"state": LEVEL})
    for a in np.vstack([np.repeat(actions[:1], steps, axis=0), actions])[:30]:
        plain.step(a)
    for a in actions:
        env.step(a)
    assert np.max(np.abs(env.state - plain.state)) < 1e-12


def test_in_rate_mode_the_delay_holds_back_the_action_not_the_rate_loop():
    """The delayed env flies the undelayed one fed the first action `d` more times: the loop sees the rate now."""
    d = 3
    actions = np.array([HOVER, 0.0]) + np.random.default_rng(4).uniform(-0.3, 0.3, (40, 2))
    env = _single(action_mode="rate", delay=0.03, dt=0.01, substeps=2)
    plain = _single(action_mode="rate", dt=0.01, substeps=1)
    env.reset(seed=0, options={"state": LEVEL})
    plain.reset(seed=0, options={"state": LEVEL})
    for a in actions:
        env.step(a)
    for a in np.vstack([np.repeat(actions[:1], d, axis=0), np.repeat(actions, 2, axis=0)])[:80]:
        plain.step(a)
    assert np.max(np.abs(env.state - plain.state)) < 1e-12


# -- sensors ----------------------------------------------------------------------------------------------------

def _noisy_run(n, steps, seed, **kw):
    """True and observed states (steps + 1, n, 6) of hover-held vehicles, level at the target."""
    envs = _vector(n, max_steps=steps + 1, **kw)
    envs.reset(seed=seed, options={"state": np.tile(LEVEL, (n, 1))})
    true, seen = [envs.state], [envs.observed_state]
    action = np.tile(envs.hover_action, (n, 1))
    for _ in range(steps):
        envs.step(action)
        true.append(envs.state)
        seen.append(envs.observed_state)
    return np.array(true), np.array(seen), envs


def _sd_in_band(errors, sigma):
    """Whether the sample variance of errors (about their mean) is within the 99.9 % chi-square band of sigma^2."""
    k = errors.size
    stat = (k - 1) * np.var(errors, ddof=1) / sigma**2
    return chi2.ppf(0.0005, k - 1) < stat < chi2.ppf(0.9995, k - 1)


def test_observed_state_has_the_sensors_statistics():
    scale, n, steps = 2.0, 100, 60
    true, seen, envs = _noisy_run(n, steps, 5, sensor_noise=scale)
    s = Sensors()
    T = envs.control_period
    assert np.all(envs.noise_scale == scale)
    for j, sigma in ((0, s.sigma[0]), (1, s.sigma[1]), (2, s.sigma[2])):
        e = (seen[:, :, j] - true[:, :, j]).ravel()
        assert abs(e.mean()) < 4.0 * scale * sigma / math.sqrt(e.size)
        assert _sd_in_band(e, scale * sigma)
    # the gyro: the true rate plus the (uncompensated) bias plus noise
    e = (seen[:, :, 5] - true[:, :, 5]).ravel()
    drift = 4.0 * scale * s.bias_walk * math.sqrt(steps * T)
    assert abs(e.mean() - s.gyro_bias) < 4.0 * scale * s.sigma[3] / math.sqrt(e.size) + drift
    # velocities: differences of successive measured positions over the period, zero at the first observation
    assert np.all(seen[0, :, 3:5] == 0.0)
    for j in (0, 1):
        fd_true = (true[1:, :, j] - true[:-1, :, j]) / T
        e = (seen[1:, :, 3 + j] - fd_true)
        assert np.allclose(e, (seen[1:, :, j] - true[1:, :, j] - seen[:-1, :, j] + true[:-1, :, j]) / T,
                           atol=1e-9)
        e = e[1:].ravel()  # past the first difference: each a difference of two independent noises
        assert abs(e.mean()) < 4.0 * math.sqrt(2.0) * scale * s.sigma[0] / T / math.sqrt(e.size) * 2.0
        assert np.std(e) == pytest.approx(math.sqrt(2.0) * scale * s.sigma[0] / T, rel=0.05)


def test_noise_changes_the_observation_only():
    """Reward, termination and the true trajectory are those of the exact env; the observation is the observed state's."""
    kw = {"action_mode": "rate", "max_steps": 80}
    noisy, exact = _single(sensor_noise=1.5, **kw), _single(**kw)
    o1, _ = noisy.reset(seed=4)
    o0, _ = exact.reset(seed=4)
    assert np.array_equal(noisy.state, exact.state) and not np.array_equal(o1, o0)
    rng = np.random.default_rng(0)
    for _ in range(60):
        a = rng.uniform(-0.3, 0.3, 2) + np.array([HOVER, 0.0])
        r1 = noisy.step(a)
        r0 = exact.step(a)
        assert np.array_equal(noisy.state, exact.state) and r1[1:4] == r0[1:4]
        seen = noisy.observed_state
        assert np.array_equal(r1[0], noisy.task.observe_state(noisy.batch, seen[None])[0])
        if r0[2]:
            break


def test_estimate_is_better_than_the_raw_observed_velocities():
    n, steps = 40, 80
    true, raw, _ = _noisy_run(n, steps, 8, sensor_noise=1.0)
    true_e, est, _ = _noisy_run(n, steps, 8, sensor_noise=1.0, observation="estimate")
    assert np.max(np.abs(true - true_e)) < 1e-9  # the same flights (the estimate's env flies the array path)
    late = slice(20, None)  # after the filter's start
    raw_err = np.sqrt(np.mean((raw[late, :, 3:5] - true[late, :, 3:5]) ** 2))
    est_err = np.sqrt(np.mean((est[late, :, 3:5] - true[late, :, 3:5]) ** 2))
    assert est_err < 0.2 * raw_err
    rate_raw = np.sqrt(np.mean((raw[late, :, 5] - true[late, :, 5]) ** 2))
    rate_est = np.sqrt(np.mean((est[late, :, 5] - true[late, :, 5]) ** 2))
    assert rate_est < rate_raw  # the filter also estimates the gyro's bias


def test_the_estimate_is_the_chapter_11_kalman_filter_run_on_the_measurements():
    from quad2d.envs.imperfections import FILTER_FORCE_SIGMA
    from quad2d.kalman import KalmanFilter

    scale = 1.5
    env = _single(sensor_noise=scale, observation="estimate", lag=0.02, delay=0.02)
    env.reset(seed=3, options={"state": LEVEL})
    base = Sensors()
    sensors = Sensors(*(scale * np.array([base.sigma[0], base.sigma[2], base.sigma[3]])), gyro_bias=base.gyro_bias,
                      bias_walk=scale * base.bias_walk)
    force = np.array(FILTER_FORCE_SIGMA) * P.m * P.g * np.array([1.0, 1.0, P.l])
    kf = KalmanFilter(P, sensors, env.control_period, force)  # the nominal vehicle: it knows no lag nor delay
    eta = env.measurement
    kf.x = np.array([eta[0], eta[1], eta[2], 0.0, 0.0, eta[3], 0.0])  # started from the first measurement
    assert np.array_equal(env.observed_state, kf.state)
    rng = np.random.default_rng(1)
    for _ in range(50):
        a = HOVER + rng.uniform(-0.1, 0.1, 2)
        env.step(a)
        kf.predict(_rotor_input(a[None], P.F_max)[0])
        kf.update(env.measurement)
        assert np.allclose(env.observed_state, kf.state, rtol=0.0, atol=1e-12)


def test_a_zero_noise_scale_sees_the_state_and_the_gyro_bias():
    """Scale 0: exact positions and angle, the rate off by the gyro's mean bias (kept), velocities by differences."""
    env = _single(sensor_noise=0.0)
    env.reset(seed=2)
    bias = Sensors().gyro_bias
    previous = env.state
    seen = env.observed_state
    assert np.array_equal(seen[:3], previous[:3]) and np.all(seen[3:5] == 0.0) and seen[5] == previous[5] + bias
    for _ in range(20):
        env.step(env.hover_action)
        x, seen = env.state, env.observed_state
        assert np.array_equal(seen[:3], x[:3]) and seen[5] == x[5] + bias
        assert np.array_equal(seen[3:5], (x[:2] - previous[:2]) / env.control_period)
        previous = x


def test_zero_lag_and_delay_keep_the_default_fast_path():
    from quad2d.envs.core import QuadBatch

    env = _single(lag=0.0, delay=(0.0, 0.0), action_mode="rate")
    assert type(env.batch) is QuadBatch and not env.gap.active
    a = _episodes(env, 200, 1)
    b = _episodes(_single(action_mode="rate"), 200, 1)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))


# -- reality ----------------------------------------------------------------------------------------------------

def _episodes(env, steps, seed, actions=None):
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        a = rng.uniform(-1, 1, 2).astype(np.float32) if actions is None else actions
        obs, r, te, tr, _ = env.step(a)
        out.append(np.append(obs, [r, te, tr]))
        if te or tr:
            out.append(env.reset()[0])
    return out


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("kw", [{}, {"action_mode": "rate", "domain_randomisation": True, "gusts": True}])
def test_a_nominal_vehicle_is_the_env_without_reality_bit_for_bit(env_id, kw):
    p = dataclasses.replace(P, m=0.5, drag=0.02)
    a = _episodes(_single(env_id, reality=Vehicle(p), **kw), 300, 2)
    b = _episodes(_single(env_id, params=p, **kw), 300, 2)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))


def test_the_array_path_with_no_effect_matches_the_fast_path():
    """A zero residual sends the vehicle through the array physics: the same flights to rounding."""
    zero = Vehicle(P, residual=lambda X, u: np.zeros((3, X.shape[1])))
    a = _episodes(_single(reality=zero, action_mode="rate", max_steps=100), 200, 3)
    b = _episodes(_single(action_mode="rate", max_steps=100), 200, 3)
    assert len(a) == len(b) and all(np.allclose(x, y, rtol=0.0, atol=1e-9) for x, y in zip(a, b))


def test_thrust_gain_and_com_offset_give_the_closed_form_torque():
    g1, g2, e = 1.08, 0.94, 0.01
    dt = 0.01
    env = _single(reality=Vehicle(P, thrust_gain=(g1, g2), com_offset=e), dt=dt, substeps=1)
    env.reset(seed=0, options={"state": LEVEL})
    a = np.array([HOVER + 0.1, HOVER - 0.05])
    F1, F2 = (a + 1.0) * 0.5 * P.F_max
    env.step(a)
    u1, u2 = g1 * F1 + g2 * F2, g1 * F1 - g2 * F2
    assert env.batch.u[0] == pytest.approx([u1, u2], rel=1e-14)
    torque = P.l * u2 - e * u1  # N m
    # a torque that does not depend on the state: phi_dot grows by torque / I * dt, phi by half of that times dt
    assert env.state[5] == pytest.approx(torque / P.I * dt, rel=1e-12)
    assert env.state[2] == pytest.approx(0.5 * torque / P.I * dt**2, rel=1e-12)


def test_battery_sag_lowers_the_thrust_linearly():
    sag, dt = 0.05, 0.01
    env = _single(reality=Vehicle(P, battery_sag=sag), dt=dt, substeps=1, max_steps=400)
    env.reset(seed=0, options={"state": LEVEL})
    a = np.array([HOVER + 0.2, HOVER + 0.2])
    F = (a[0] + 1.0) * 0.5 * P.F_max
    thrust = []
    for _ in range(300):
        env.step(a)
        thrust.append(env.batch.rotor_thrust[0].copy())
    t = dt * np.arange(300)  # time since reset at the start of each physics step
    assert np.allclose(np.array(thrust), (F * (1.0 - sag * t))[:, None], rtol=1e-14, atol=0.0)


def test_quadratic_drag_slows_a_coasting_vehicle_as_the_closed_form():
    """Level, thrust = weight, gliding along y: v' = -(c/m) v^2, so v = v0 / (1 + c v0 t / m)."""
    c, v0, dt = 0.4, 1.0, 0.005
    env = _single(reality=Vehicle(P, drag_quadratic=c), dt=dt, substeps=4, max_steps=1000)
    x0 = np.array([-1.0, TARGET[1], 0.0, v0, 0.0, 0.0])
    env.reset(seed=0, options={"state": x0})
    for k in range(1, 51):
        env.step(np.array([HOVER, HOVER]))
        t = k * env.control_period
        y_dot = v0 / (1.0 + c * v0 * t / P.m)
        y = x0[0] + P.m / c * math.log1p(c * v0 * t / P.m)
        assert env.state[3] == pytest.approx(y_dot, rel=1e-9)
        assert env.state[0] == pytest.approx(y, rel=1e-9, abs=1e-9)
        assert abs(env.state[4]) < 1e-12 and env.state[2] == 0.0


def test_the_residual_is_added_at_every_stage():
    """Constant residual accelerations give the closed form of constant acceleration (RK4 is exact on it)."""
    for acc in (np.array([0.3, -0.2, 0.0]), np.array([0.0, 0.0, 0.5])):
        env = _single(reality=Vehicle(P, residual=lambda X, u, acc=acc: np.tile(acc[:, None], (1, X.shape[1]))),
                      dt=0.01, substeps=2)
        env.reset(seed=0, options={"state": LEVEL})
        env.step(np.array([HOVER, HOVER]))
        T = env.control_period
        moved = acc != 0.0  # a body rate tilts the thrust: then only phi's closed form holds
        assert env.state[3:][moved] == pytest.approx((acc * T)[moved], rel=1e-12, abs=1e-15)
        assert (env.state[:3] - LEVEL[:3])[moved] == pytest.approx((0.5 * acc * T**2)[moved], rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("which", ["every-effect", "real_vehicle"])
def test_the_env_flies_a_vehicle_as_the_reference_physics_does(which):
    """quad2d.reality.fly, an independent implementation of a Vehicle's physics, on the same commands."""
    from quad2d.reality import fly, real_vehicle

    vehicle = REAL if which == "every-effect" else real_vehicle()
    dt, substeps, steps = 0.005, 2, 80
    env = _single(reality=vehicle, dt=dt, substeps=substeps, max_steps=1000)
    env.reset(seed=0, options={"state": LEVEL})
    p = vehicle.params
    hover = p.m * p.g / p.F_max - 1.0
    actions = hover + np.random.default_rng(6).uniform(-0.15, 0.15, (steps, 2))
    states = [env.state]
    for a in actions:
        env.step(a)
        states.append(env.state)
    table = np.repeat(_rotor_input(actions, p.F_max), substeps, axis=0)
    log = fly(vehicle, np.vstack([table, table[-1:]]), duration=steps * substeps * dt, dt=dt, x0=LEVEL, seed=0)
    assert np.max(np.abs(np.array(states) - log.x[::substeps])) < 1e-12


# -- vector == single, check_env, errors ------------------------------------------------------------------------

@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("kw", OPTIONS)
def test_vector_env_is_the_single_envs_bit_for_bit(env_id, kw):
    n, seed, max_steps = 3, 10, 40
    envs = _vector(n, env_id, max_steps=max_steps, **kw)
    singles = [_single(env_id, max_steps=max_steps, **kw) for _ in range(n)]
    obs, _ = envs.reset(seed=seed)
    assert np.array_equal(obs, np.array([e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]))
    rng = np.random.default_rng(0)
    ended = 0
    for k in range(100):
        a = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        if k % 3:
            a[:] = envs.hover_action
        obs, r, te, tr, infos = envs.step(a)
        for i, e in enumerate(singles):
            o, ri, tei, tri, _ = e.step(a[i])
            assert ri == r[i] and tei == te[i] and tri == tr[i]
            if tei or tri:
                ended += 1
                assert np.array_equal(infos["final_obs"][i], o)
                o, _ = e.reset()
            assert np.array_equal(obs[i], o)
            assert np.array_equal(envs.state[i], e.state)
            assert envs.episode_lag[i] == e.episode_lag and envs.noise_scale[i] == e.noise_scale
    assert ended >= n


@pytest.mark.parametrize("env_id", quad2d.envs.ENV_IDS)
@pytest.mark.parametrize("kw", OPTIONS)
def test_check_env_passes_with_the_options(env_id, kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id, render_mode="rgb_array", **kw).unwrapped)


def test_default_episodes_draw_what_they_always_drew():
    """Every imperfection draws after the start, the vehicle and the gust: the first episode's start is unmoved."""
    base = _single(domain_randomisation=True, gusts=True)
    base.reset(seed=7)
    for kw in ({"lag": (0.0, 0.1)}, {"delay": (0.0, 0.05)}, {"sensor_noise": (0.5, 1.0)}, {"reality": REAL}):
        env = _single(domain_randomisation=True, gusts=True, **kw)
        env.reset(seed=7)
        assert np.array_equal(env.state, base.state) and np.array_equal(env.gust, base.gust)
        if "reality" not in kw:
            assert np.array_equal(env.vehicle_params, base.vehicle_params)


def test_ranges_are_drawn_per_episode_within_them():
    env = _single(lag=(0.02, 0.08), delay=(0.01, 0.05), sensor_noise=(0.5, 2.0))
    seen = []
    for seed in range(20):
        env.reset(seed=seed)
        seen.append((env.episode_lag, env.episode_delay, env.noise_scale))
        assert env.episode_delay_steps == math.ceil(round(env.episode_delay / 0.01, 9))
    seen = np.array(seen)
    assert np.all(seen.min(axis=0) >= [0.02, 0.01, 0.5]) and np.all(seen.max(axis=0) <= [0.08, 0.05, 2.0])
    assert np.all(np.ptp(seen, axis=0) > 0.0)


BAD = [
    ({"lag": -0.01}, "lag must be"), ({"lag": 0.3}, "lag must be"), ({"lag": float("nan")}, "lag must be"),
    ({"lag": (0.1, 0.05)}, "low <= high"), ({"lag": (0.1,)}, "lag must be"), ({"lag": "fast"}, "lag must be"),
    ({"lag": True}, "lag must be"), ({"lag": (0.0, float("inf"))}, "lag must be"),
    ({"delay": 0.1}, "delay must be"), ({"delay": -1e-3}, "delay must be"), ({"delay": (0.05, 0.01)}, "delay must be"),
    ({"sensor_noise": -1.0}, "sensor_noise must be"), ({"sensor_noise": 11.0}, "sensor_noise must be"),
    ({"sensor_noise": "loud"}, "sensor_noise must be"), ({"sensor_noise": (2.0, 1.0)}, "sensor_noise must be"),
    ({"observation": "belief"}, "observation must be"), ({"observation": "estimate"}, "needs sensor noise"),
    ({"observation": "estimate", "sensor_noise": 0.0}, "needs sensor noise"),
    ({"observation": "estimate", "sensor_noise": (0.0, 1.0)}, "needs sensor noise"),
    ({"reality": P}, "reality must be"), ({"reality": REAL, "lag": 0.01}, "lag= with it"),
    ({"reality": REAL, "sensor_noise": 1.0}, "sensor_noise= with it"), ({"reality": REAL, "delay": 0.0}, "delay"),
]


@pytest.mark.parametrize("kw, message", BAD)
@pytest.mark.parametrize("vector", [False, True])
def test_bad_options_are_value_errors(kw, message, vector):
    with pytest.raises(ValueError, match=message):
        if vector:
            _vector(2, **kw)
        else:
            _single(**kw)


def test_a_residual_of_the_wrong_shape_is_a_value_error():
    env = _single(reality=Vehicle(P, residual=lambda X, u: np.zeros(3)))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="residual"):
        env.step(env.hover_action)
