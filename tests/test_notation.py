"""The notation table covers the book's symbols and agrees with Params."""

from dataclasses import fields

import pytest

from quad2d import Params
from quad2d.notation import notation_rows, notation_table

ROWS = notation_rows()
BY_CODE = {r.code: r for r in ROWS}


def test_every_params_field_with_its_unit_and_default():
    defaults, realistic = Params(), Params.realistic()
    for f in fields(Params):
        row = BY_CODE[f"params.{f.name}"]
        assert row.unit == Params.UNITS[f.name]
        assert row.default == getattr(defaults, f.name)
        assert row.realistic == getattr(realistic, f.name)
        if f.name in ("m", "g", "l", "I"):
            assert row.symbol == f.name  # the body's parameters are written as in code


def test_defaults_follow_the_params_given():
    other = Params(m=2.5, l=0.3)
    rows = {r.code: r for r in notation_rows(other)}
    assert rows["params.m"].default == 2.5
    assert rows["params.l"].default == 0.3
    assert "| 2.5 |" in notation_table(other)


def test_code_names_and_symbols_are_unique():
    codes = [r.code for r in ROWS]
    symbols = [r.symbol for r in ROWS]
    assert len(set(codes)) == len(codes)
    assert len(set(symbols)) == len(symbols)


@pytest.mark.parametrize(
    "code, unit",
    [
        ("t", "s"), ("y", "m"), ("z", "m"), ("phi", "rad"), ("y_dot", "m/s"), ("z_dot", "m/s"),
        ("phi_dot", "rad/s"), ("x", "m, m, rad, m/s, m/s, rad/s"), ("u", "N"), ("u1", "N"),
        ("u2", "N"), ("F1", "N"), ("F2", "N"), ("dt", "s"), ("tau", "N m"), ("(y, z)", "-"),
        ("dynamics", "units of x per second"),
    ],
)
def test_the_book_symbols_are_covered_with_units(code, unit):
    assert BY_CODE[code].unit == unit
    assert BY_CODE[code].default is None  # only parameters have defaults


def test_markdown_table_has_one_row_per_entry_and_shows_defaults():
    lines = notation_table().splitlines()
    assert lines[0].startswith("| Symbol |") and lines[1].startswith("|---")
    body = lines[2:]
    assert len(body) == len(ROWS)
    for line, row in zip(body, ROWS):
        cells = [c.strip() for c in line.strip("|").split("|")]
        assert len(cells) == 6, line
        assert cells[0] == f"${row.symbol}$" and cells[1] == f"`{row.code}`"
    m_line = next(line for line in body if "`params.m`" in line)
    assert m_line.endswith(f"| {Params().m:g} | {Params.realistic().m:g} |") and "| kg |" in m_line
    F_line = next(line for line in body if "`params.F_max`" in line)
    assert F_line.endswith(f"| none | {Params.realistic().F_max:g} |")
    g_line = next(line for line in body if "`params.g`" in line)
    assert "m/s²" in g_line


def test_identity_and_inertia_do_not_share_a_symbol():
    symbols = {r.symbol for r in ROWS}
    assert "I" in symbols and r"\mathbb{I}_n" in symbols
    assert BY_CODE["np.eye(n)"].symbol != BY_CODE["params.I"].symbol
    # the step index is not a gain, the rotation is not the LQR weight
    assert BY_CODE["k"].unit == "-" and BY_CODE["kp"].symbol == "k_p"
    assert BY_CODE["rotation_x(phi)"].symbol != BY_CODE["R"].symbol


def test_ned_note_matches_the_dynamics():
    """The note's equations in NED axes are the package's dynamics, converted."""
    import re

    import numpy as np

    from quad2d import dynamics, thrusts_from_inputs
    from quad2d.notation import axes_note

    note = axes_note()
    assert r"\phi_{NED} = -\phi" in note and "z_{NED} = -z" in note
    assert "m\\ddot y = (F_1 + F_2)\\sin\\phi_{NED}" in note
    assert "m\\ddot z_{NED} = m g - (F_1 + F_2)\\cos\\phi_{NED}" in note
    assert "I\\ddot\\phi_{NED} = -l\\,(F_1 - F_2)" in note
    p = Params()
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = rng.uniform(-2, 2, 6)
        u = rng.uniform([0, -1], [20, 1])
        xdot = dynamics(x, u, p)
        F1, F2 = (float(v) for v in thrusts_from_inputs(u))
        phi_ned = -x[2]
        # the three equations of the note, in NED variables
        assert np.isclose(p.m * xdot[3], (F1 + F2) * np.sin(phi_ned))
        assert np.isclose(p.m * -xdot[4], p.m * p.g - (F1 + F2) * np.cos(phi_ned))
        assert np.isclose(p.I * -xdot[5], -p.l * (F1 - F2))
    assert not re.search(r"\$\$", note)  # inline math only: it sits in a list


# The book-wide decisions for estimation (chapter 12) and learning (chapters 13-15): symbol -> code name.
ESTIMATION = {
    r"\boldsymbol{\eta}_k": "eta", "H": "H", r"\boldsymbol{\nu}_k": "nu", "S_k": "S", r"\beta": "bias",
    r"\Sigma_k": "Sigma", r"\Sigma_w": "Sigma_w", r"\Sigma_v": "Sigma_v", "K_f": "K_f", r"\mathbb{I}_n": "np.eye(n)",
    r"\varepsilon_k": "nees", r"\varepsilon_{\nu,k}": "nis", r"q_\beta": "bias_walk",
}
LEARNING = {
    r"\mathbf{x}_t": "x (in an episode)", r"\mathbf{o}_t": "obs", r"\mathbf{a}_t": "action", "r_t": "reward",
    r"\pi_{\boldsymbol\theta}": "Policy", r"\boldsymbol{\theta}": "theta", r"\boldsymbol{\psi}": "theta_v",
    r"V(\mathbf{x})": "value", r"\gamma": "gamma", "G_t": "rewards_to_go", r"\hat{A}_t": "adv",
    r"\lambda_{\mathrm{GAE}}": "PPOConfig.lam", r"\epsilon_{\mathrm{clip}}": "PPOConfig.clip",
    r"\sigma_{\mathrm{ES}}": "ESConfig.sigma", r"n_{\mathrm{pop}}": "2 * ESConfig.pairs", r"n_{\mathrm{batch}}": "batch",
    r"\alpha": "lr", r"\bar{\mathbf{x}}_t": "x_bar", r"\mathcal{L}": "loss", "c_d": "params.drag",
}
BY_SYMBOL = {r.symbol: r for r in ROWS}


@pytest.mark.parametrize("symbol, code", [*ESTIMATION.items(), *LEARNING.items()])
def test_estimation_and_learning_symbols_are_in_the_table_with_code_meaning_and_unit(symbol, code):
    row = BY_SYMBOL[symbol]
    assert row.code == code
    assert row.meaning and row.unit


def test_one_meaning_per_symbol():
    # no symbol, and no code name, appears twice; the symbols the decisions keep apart stay apart
    symbols = [r.symbol for r in ROWS]
    assert sorted(s for s in set(symbols) if symbols.count(s) > 1) == []
    assert "b" not in symbols and "s_t" not in symbols and r"\phi_v" not in symbols
    assert BY_SYMBOL[r"\zeta"].code == "zeta" and "damping" in BY_SYMBOL[r"\zeta"].meaning
    assert "LQR" in BY_SYMBOL["Q"].meaning and "LQR" in BY_SYMBOL["R"].meaning
    assert "state-feedback" in BY_SYMBOL["K"].meaning and "loop gain" in BY_SYMBOL["L(s)"].meaning
    assert "eigenvalue" in BY_SYMBOL[r"\lambda"].meaning and "body angle" in BY_SYMBOL[r"\phi"].meaning
    # the table's cells never hold a pipe, which would split a Markdown row
    for r in ROWS:
        assert "|" not in r.meaning + r.unit + r.code + r.symbol, r


def test_the_estimation_code_names_exist_in_the_package():
    import numpy as np

    from quad2d import kalman
    from quad2d.kalman import ComplementaryFilter, KalmanFilter
    from quad2d.learn.es import ESConfig
    from quad2d.learn.ppo import PPOConfig
    from quad2d.sensors import Sensors

    s = Sensors()
    kf = KalmanFilter(Params.realistic(), s, 0.004, [0.05, 0.05, 5e-4])
    kf.predict(kf.u_hover)
    kf.update(np.zeros(4))
    for name in ("H", "Phi", "Gamma", "Sigma", "Sigma_w", "Sigma_v", "K_f", "x", "bias"):
        assert hasattr(kf, name), name
    assert hasattr(s, "bias_walk") and hasattr(s, "bias_sigma") and hasattr(kalman, "nees")
    assert hasattr(kf, "nis") and hasattr(ComplementaryFilter(Params.realistic(), 0.004), "tau")
    assert {"lam", "clip"} <= set(PPOConfig.__dataclass_fields__) and {"sigma", "pairs"} <= set(
        ESConfig.__dataclass_fields__)
