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

__all__ = ["Entry", "notation_rows", "notation_table"]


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
    """

    symbol: str
    code: str
    meaning: str
    unit: str
    default: Optional[float] = None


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
}
_PARAM_SYMBOLS = {"m": "m", "g": "g", "l": "l", "I": "I", "F_max": "F_{max}", "drag": "c_d"}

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
    (r"\mathbf{w}", "wind", "wind: velocity of the air $[w_y, w_z]$", "m/s"),
    (
        r"\mathbf{d}",
        "disturbance",
        r"external force and torque on the vehicle $[d_y, d_z, d_\phi]$",
        "N, N, N m",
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
        (one per :class:`Params` field, code name ``params.<field>``) and the
        remaining symbols.
    """
    rows = [Entry(*row) for row in _BEFORE_PARAMS]
    for f in fields(Params):
        rows.append(
            Entry(
                symbol=_PARAM_SYMBOLS[f.name],
                code=f"params.{f.name}",
                meaning=_PARAM_MEANINGS[f.name],
                unit=Params.UNITS[f.name],
                default=getattr(params, f.name),
            )
        )
    rows += [Entry(*row) for row in _AFTER_PARAMS]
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
        columns symbol, code, meaning, unit and default value.

    Examples
    --------
    >>> print(notation_table().splitlines()[0])
    | Symbol | Code | Meaning | Unit | Default |
    """
    lines = ["| Symbol | Code | Meaning | Unit | Default |", "|---|---|---|---|---|"]
    for r in notation_rows(params):
        if r.code.startswith("params.") and r.default is None:
            default = "none"
        else:
            default = "" if r.default is None else f"{r.default:g}"
        lines.append(
            f"| ${r.symbol}$ | `{r.code}` | {r.meaning} | {_unit_markdown(r.unit)} | {default} |"
        )
    return "\n".join(lines)
