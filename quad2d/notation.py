"""The book's notation: every symbol, its name in code, meaning and unit.

One table serves the whole book (chapter 0 displays it).  The default value of
each physical parameter is read from :class:`quad2d.Params`, and its unit from
``Params.UNITS``, so the table cannot drift from the code.

Examples
--------
>>> rows = notation_rows()
>>> [r.code for r in rows][:4]
['t', 'y', 'z', 'phi']
>>> next(r for r in rows if r.code == "params.m").default
0.8
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Optional

from .params import Params

__all__ = ["Entry", "notation_rows", "notation_table", "axes_note"]


@dataclass(frozen=True)
class Entry:
    """One row of the notation table.

    Attributes
    ----------
    symbol : str
        The symbol as LaTeX math, without dollar signs.
    code : str
        How the code spells it.
    meaning : str
        What it is, with its sign convention where it has one.
    unit : str
        SI unit (plain text, ``^`` for powers); ``"-"`` if it has none.
    default : float or None
        Default value for a parameter of :class:`quad2d.Params`, else None.
    realistic : float or None
        Its value on the realistic vehicle (:meth:`quad2d.Params.realistic`)
        for a parameter, else None.
    """

    symbol: str
    code: str
    meaning: str
    unit: str
    default: Optional[float] = None
    realistic: Optional[float] = None


# (symbol, code, meaning, unit) of everything that is not a Params field.
_BEFORE_PARAMS = [
    ("t", "t", "time", "s"),
    ("y", "y", "horizontal position of C (world y axis, to the right)", "m"),
    ("z", "z", "height of C (world z axis, up)", "m"),
    (r"\phi", "phi", "body angle, positive counter-clockwise (turning y towards z)", "rad"),
    (r"\dot{y}", "y_dot", "horizontal velocity", "m/s"),
    (r"\dot{z}", "z_dot", "vertical velocity", "m/s"),
    (r"\dot{\phi}", "phi_dot", "angular rate, positive counter-clockwise", "rad/s"),
    (
        r"\mathbf{x}",
        "x",
        r"state $[y, z, \phi, \dot{y}, \dot{z}, \dot{\phi}]$",
        "m, m, rad, m/s, m/s, rad/s",
    ),
    (r"\mathbf{u}", "u", "input $[u_1, u_2]$", "N"),
    ("u_1", "u1", "total thrust $F_1 + F_2$", "N"),
    (
        "u_2",
        "u2",
        "thrust difference $F_1 - F_2$ (positive turns the body counter-clockwise)",
        "N",
    ),
    ("F_1", "F1", "thrust of the rotor on the body's $+y$ arm, along the body $z$ axis", "N"),
    ("F_2", "F2", "thrust of the rotor on the body's $-y$ arm, along the body $z$ axis", "N"),
]

_PARAM_MEANINGS = {
    "m": "mass of the vehicle",
    "g": "gravitational acceleration (gravity points along $-z$)",
    "l": "arm length: distance from C to each rotor",
    "I": "moment of inertia about the $x$ axis through C",
    "F_max": "largest thrust of each rotor, $0 \\le F_1, F_2 \\le F_{max}$ (none: unlimited)",
    "drag": "linear drag coefficient: the air pushes on C with $-c_d(\\mathbf{v} - \\mathbf{w})$",
    "lag": r"time constant of the rotors' thrust lag, $\dot F_i = (F_{i,cmd} - F_i)/\tau_F$ (0: instant)",
}
_PARAM_SYMBOLS = {"m": "m", "g": "g", "l": "l", "I": "I", "F_max": "F_{max}", "drag": "c_d", "lag": r"\tau_F"}

_AFTER_PARAMS = [
    ("C", "(y, z)", "centre of mass of the vehicle; its position is $(y, z)$", "-"),
    (
        r"f(\mathbf{x}, \mathbf{u})",
        "dynamics",
        r"right-hand side of $\dot{\mathbf{x}} = f(\mathbf{x}, \mathbf{u})$",
        "units of x per second",
    ),
    (r"\tau", "tau", r"net torque about C, positive counter-clockwise ($\tau = l\,u_2$)", "N m"),
    (r"\Delta t", "dt", "integration time step", "s"),
    ("k", "k", r"step (sample) index: $\mathbf{x}_k$ is the state at $t_k$; never a gain", "-"),
    ("T", "T", "duration of a run, its final time (not a thrust: thrusts are $F$ and $u$)", "s"),
    (r"\mathbf{w}", "wind", "wind: velocity of the air $[w_y, w_z]$", "m/s"),
    (
        r"\mathcal{R}(\phi)",
        "rotation_x(phi)",
        "rotation matrix from body to world axes (not $R$, the LQR input weight)",
        "-",
    ),
    (r"E", "energy", "mechanical energy $m g z + \\tfrac12 m(\\dot y^2 + \\dot z^2) + \\tfrac12 I\\dot\\phi^2$", "J"),
    (
        r"\mathbb{I}_n",
        "np.eye(n)",
        "$n \\times n$ identity matrix (never $I$, which is always the moment of inertia)",
        "-",
    ),
    (
        "A",
        "A",
        r"state matrix of the model linearized at hover, $\partial f / \partial \mathbf{x}$; "
        r"entries $A_{ij}$ count rows and columns from 1, $A_{4,3} = -g$",
        "by entry",
    ),
    ("B", "B", r"input matrix at hover, $\partial f / \partial \mathbf{u}$", "by entry"),
    ("K", "K", r"state-feedback gain matrix, $\delta\mathbf{u} = -K\,\delta\mathbf{x}$", "by entry"),
    ("Q", "Q", "LQR weight of the state in the cost", "by entry"),
    ("R", "R", "LQR weight of the input in the cost", "by entry"),
    ("P", "P", r"solution of the Riccati equation; cost to go $\delta\mathbf{x}^T P\,\delta\mathbf{x}$", "by entry"),
    (r"\lambda", "lam", "eigenvalue of a linear system (an exponent: $e^{\\lambda t}$)", "1/s"),
    (
        "k_p",
        "kp",
        r"proportional gain of a PD loop on an error $e$: $\ddot e + k_d \dot e + k_p e = 0$, "
        r"so $k_p = \omega_n^2$",
        "1/s^2",
    ),
    ("k_d", "kd", r"derivative gain of that loop, $k_d = 2\zeta\omega_n$", "1/s"),
    (r"\omega_n", "omega_n", "natural frequency of a second-order loop", "rad/s"),
    (r"\zeta", "zeta", "damping ratio of a second-order loop", "-"),
    (
        r"\omega",
        "omega",
        r"angular frequency of a periodic motion or reference; its period is $2\pi/\omega$",
        "rad/s",
    ),
    ("a", "amplitude", r"amplitude of a periodic reference, e.g. $a \sin \omega t$", "m"),
    (
        r"\mathbf{d}",
        "disturbance",
        r"external force and torque on the vehicle $[d_y, d_z, d_\phi]$",
        "N, N, N m",
    ),
    (r"\tau_d", "delay", "input delay: the command computed at $t$ reaches the rotors at $t + \\tau_d$", "s"),
    (r"\boldsymbol{\xi}", "xi", "integral of the position error $\\int (y - y_t, z - z_t)\\,dt$ (LQI)", "m s"),
    ("L(s)", "L", "loop gain: what a signal is multiplied by once round a feedback loop", "-"),
]

# Model predictive control (chapter 10): the plan over a horizon, on the discrete hover model.
_MPC = [
    ("N_p", "MPC.horizon", "prediction horizon of MPC: the samples planned ahead (never $N$, the vehicles of a batch)",
     "samples"),
    ("Q_d", "Q * dt", r"state weight of the discrete cost, $Q\,\Delta t$", "by entry"),
    ("R_d", "R * dt", r"input weight of the discrete cost, $R\,\Delta t$", "by entry"),
    ("P_d", "MPC.P_d", "solution of the discrete Riccati equation: MPC's terminal weight", "by entry"),
    ("K_d", "MPC.K_d", r"discrete LQR gain, $\delta\mathbf{u}_k = -K_d\,\delta\mathbf{x}_k$", "by entry"),
]

# Estimation (chapter 12): sensors and the Kalman filter.
_ESTIMATION = [
    (
        r"\boldsymbol{\eta}_k",
        "eta",
        r"measurement at sample $k$, $[y, z, \phi, \dot\phi + \beta]$ plus noise (never $\zeta$, the damping ratio)",
        "m, m, rad, rad/s",
    ),
    ("H", "H", r"measurement matrix: the noise-free measurement is $H\mathbf{x}$ (plus the gyro bias)", "-"),
    (r"\mathbf{v}_k", "v", r"measurement noise at sample $k$, $\mathbf{v}_k \sim N(0, \Sigma_v)$", "m, m, rad, rad/s"),
    (r"\beta", "bias", r"bias of the rate gyro: it reads $\dot\phi + \beta$", "rad/s"),
    (
        r"q_\beta",
        "bias_walk",
        r"random-walk intensity of the gyro bias: over $\Delta t$ it changes by $q_\beta\sqrt{\Delta t}\,N(0, 1)$",
        "rad/s per sqrt(s)",
    ),
    (r"\sigma_{\beta,0}", "bias_sigma", "standard deviation of the gyro bias at the start of a run", "rad/s"),
    (r"\hat{\mathbf{x}}_k", "kf.x", r"the filter's estimate of the state (and of $\beta$) at sample $k$", "units of x"),
    (r"\Phi", "Phi", r"discrete state matrix $e^{A\Delta t}$ (never $\phi$, the body angle)", "-"),
    (r"\Gamma", "Gamma", r"discrete input matrix $\int_0^{\Delta t} e^{As}\,ds\,B$", "by entry"),
    (r"\Sigma_k", "Sigma", "covariance of the error of the state estimate at sample $k$ (never $P$, the Riccati solution)",
     "by entry"),
    (r"\Sigma_w", "Sigma_w", "process-noise covariance of the filter's model (never $Q$, the LQR weight)", "by entry"),
    (r"\Sigma_v", "Sigma_v", "measurement-noise covariance (never $R$, the LQR weight)", "by entry"),
    (r"\boldsymbol{\nu}_k", "nu", r"innovation $\boldsymbol{\eta}_k - H\hat{\mathbf{x}}_k^-$", "m, m, rad, rad/s"),
    ("S_k", "S", r"innovation covariance $H\Sigma_k^- H^T + \Sigma_v$", "by entry"),
    ("K_f", "K_f", "Kalman (filter) gain (never $K$, the state-feedback gain, nor $L$, the loop gain)", "by entry"),
    (r"\varepsilon_k", "nees", r"normalised estimation error squared (NEES), $\mathbf{e}^T\Sigma_k^{-1}\mathbf{e}$", "-"),
    (r"\varepsilon_{\nu,k}", "nis", r"normalised innovation squared (NIS), $\boldsymbol{\nu}_k^T S_k^{-1}\boldsymbol{\nu}_k$",
     "-"),
    (r"\tau_c", "ComplementaryFilter.tau", "crossover time constant of a complementary filter", "s"),
]

# Learning (chapters 13-15).
_LEARNING = [
    (
        r"\mathbf{x}_t",
        "x (in an episode)",
        r"state at step $t$ of an episode (never $s_t$); simulation samples stay $\mathbf{x}_k$",
        "m, m, rad, m/s, m/s, rad/s",
    ),
    (r"(\cdot)_t", "t (in an episode)", "step index in an episode, as a subscript", "-"),
    (r"\mathbf{o}_t", "obs", "observation: what the policy is given at step $t$", "by entry"),
    (r"\mathbf{a}_t", "action", "action the policy takes at step $t$", "by entry"),
    ("r_t", "reward", "reward after the action at step $t$", "-"),
    (r"\boldsymbol{\theta}", "theta", "policy parameters", "-"),
    (r"\pi_{\boldsymbol\theta}", "Policy", r"policy with parameters $\boldsymbol{\theta}$: the action given the observation", "-"),
    (r"\boldsymbol{\psi}", "theta_v", r"critic (value) parameters (never $\phi$, the body angle)", "-"),
    (r"V(\mathbf{x})", "value", "value function: the expected return from a state", "-"),
    (r"\gamma", "gamma", "discount factor of the return", "-"),
    ("G_t", "rewards_to_go", r"return (reward-to-go) from step $t$, $\sum_{i \ge t} \gamma^{i-t} r_i$", "-"),
    (r"\hat{A}_t", "adv", "advantage estimate at step $t$ (never bare $A$, the state matrix)", "-"),
    (r"\lambda_{\mathrm{GAE}}", "PPOConfig.lam", r"parameter of generalised advantage estimation (bare $\lambda$ is an eigenvalue)",
     "-"),
    (r"\epsilon_{\mathrm{clip}}", "PPOConfig.clip", "clip range of PPO's probability ratio", "-"),
    (r"\sigma_{\mathrm{ES}}", "ESConfig.sigma", "perturbation scale of evolution strategies", "-"),
    (r"n_{\mathrm{pop}}", "2 * ESConfig.pairs", "population size of evolution strategies", "-"),
    (r"n_{\mathrm{batch}}", "batch", "batch size (never $B$, the input matrix)", "-"),
    (r"\alpha", "lr", "learning rate, Adam's step size", "-"),
    (r"\mathcal{L}", "loss", "loss minimised by a learner", "-"),
    (
        r"\bar{\mathbf{x}}_t",
        "x_bar",
        r"adjoint of backpropagation through time, $\partial\mathcal{L}/\partial\mathbf{x}_t$ (never $\lambda$)",
        "1/units of x",
    ),
]


def notation_rows(params: Params = Params()) -> list[Entry]:
    """Every symbol of the book, in reading order.

    Parameters
    ----------
    params : Params, optional
        Where the parameter defaults come from (the book's defaults if omitted).

    Returns
    -------
    list of Entry
        Coordinates and state first, then inputs and thrusts, the parameters
        (one per :class:`Params` field, code name ``params.<field>``), the
        remaining symbols of the model and its control, then those of model
        predictive control (chapter 10), of estimation (chapter 12) and of
        learning (chapters 13 to 15).
    """
    rows = [Entry(*row) for row in _BEFORE_PARAMS]
    realistic = Params.realistic()
    for f in fields(Params):
        rows.append(
            Entry(
                symbol=_PARAM_SYMBOLS[f.name],
                code=f"params.{f.name}",
                meaning=_PARAM_MEANINGS[f.name],
                unit=Params.UNITS[f.name],
                default=getattr(params, f.name),
                realistic=getattr(realistic, f.name),
            )
        )
    rows += [Entry(*row) for row in _AFTER_PARAMS + _MPC + _ESTIMATION + _LEARNING]
    return rows


def _unit_markdown(unit: str) -> str:
    """``m/s^2`` -> ``m/s²``; ``-`` (no unit) -> an en dash."""
    return "–" if unit == "-" else unit.replace("^2", "²")


def notation_table(params: Params = Params()) -> str:
    """The notation table as Markdown (a pipe table with ``$...$`` math).

    Parameters
    ----------
    params : Params, optional
        Where the parameter defaults come from.

    Returns
    -------
    str
        Header row, separator row and one row per :func:`notation_rows` entry,
        columns symbol, code, meaning, unit, default value (the source post's
        vehicle unless ``params`` says otherwise) and the realistic vehicle's value.

    Examples
    --------
    >>> print(notation_table().splitlines()[0])
    | Symbol | Code | Meaning | Unit | Default | Realistic |
    """
    lines = ["| Symbol | Code | Meaning | Unit | Default | Realistic |", "|---|---|---|---|---|---|"]
    for r in notation_rows(params):
        parameter = r.code.startswith("params.")
        values = ["none" if parameter and v is None else "" if v is None else f"{v:g}" for v in (r.default, r.realistic)]
        lines.append(
            f"| ${r.symbol}$ | `{r.code}` | {r.meaning} | {_unit_markdown(r.unit)} | {values[0]} | {values[1]} |"
        )
    return "\n".join(lines)


def axes_note() -> str:
    """A note, as Markdown, on aerospace (north-east-down) axes and the sign of the roll angle.

    Returns
    -------
    str
        A paragraph and a list: in north-east-down world axes and
        forward-right-down body axes, drawn with ``y`` to the right as in this
        book, ``z`` points down and ``x`` into the page, so a positive roll
        turns the right-hand side down (clockwise on the page).  Hence
        ``phi_NED = -phi``, ``z_NED = -z``, ``y_NED = y``, and the equations of
        motion in those axes, which the package's tests check against
        :func:`quad2d.dynamics`.
    """
    return (
        "**Aerospace axes.** Flight-control texts and autopilots (PX4, ArduPilot) use "
        "north-east-down (NED) world axes and forward-right-down body axes: $z$ points *down*. "
        "Drawn as in this book, with $y$ to the right, the $x$ axis then points *into* the page "
        "(forward, away from a reader behind the vehicle), and a positive roll angle turns $y$ "
        "towards the downward $z$: the right-hand side goes down, clockwise on the page, the "
        "opposite of this book's $\\phi$. Converting:\n\n"
        "- $y_{NED} = y$, $z_{NED} = -z$ (height is $-z_{NED}$), $\\phi_{NED} = -\\phi$;\n"
        "- the thrusts point along the body's $-z_{NED}$ axis, and the equations of motion read "
        "$m\\ddot y = (F_1 + F_2)\\sin\\phi_{NED}$, "
        "$m\\ddot z_{NED} = m g - (F_1 + F_2)\\cos\\phi_{NED}$, "
        "$I\\ddot\\phi_{NED} = -l\\,(F_1 - F_2)$: the rotor on the right ($F_1$) pushing harder "
        "rolls the vehicle left-side down, a negative roll in NED axes.\n"
    )
