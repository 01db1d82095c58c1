"""Input checks shared by the public functions (one place for the messages).

Every public function of :mod:`quad2d` checks its arguments with these helpers,
so that bad input gives a :class:`ValueError` that names the argument, what was
expected (shape, unit, range) and what was given.  What is not a real number is
refused: strings (even numeric ones), booleans where a number is meant,
complex numbers, dates and times, masked arrays, Python ints beyond the range
of a float.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

#: What a state vector holds, for messages.
STATE_LABELS = "[y, z, phi, y_dot, z_dot, phi_dot]"

#: What an input vector holds, for messages.
INPUT_LABELS = "[u1, u2] = [F1 + F2, F1 - F2]"

_FLOAT_MAX = float(np.finfo(float).max)


def show(value, limit: int = 120) -> str:
    """``repr(value)``, cut to ``limit`` characters for a message."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 5] + " ...)"


def as_float_array(value, name: str) -> np.ndarray:
    """Convert ``value`` to a float array or raise a ValueError naming it.

    Accepts real numbers (bool, int and float dtypes, and objects that are
    :class:`numbers.Real`); refuses strings, complex, datetime and timedelta
    values, masked arrays and ints too large for a float.
    """
    if isinstance(value, np.ma.MaskedArray):
        raise ValueError(
            f"{name} must be an array of real numbers, got a masked array: fill or drop the masked entries first"
        )
    try:
        arr = np.asarray(value)
        kind = arr.dtype.kind
        if kind == "O":
            if not all(isinstance(v, numbers.Real) for v in arr.flat):
                raise TypeError("not real numbers")
        elif kind not in "biuf":
            raise TypeError(f"dtype {arr.dtype}")
        arr = arr.astype(float, copy=False)
    except OverflowError:
        raise ValueError(
            f"{name} must be real numbers within the range of a float (magnitude below {_FLOAT_MAX:.3g}), "
            f"got {show(value)}"
        ) from None
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of real numbers, got {show(value)}") from exc
    return arr


def check_last_axis(arr: np.ndarray, size: int, name: str, labels: str) -> None:
    """Raise unless ``arr`` has shape (..., size)."""
    if arr.ndim == 0 or arr.shape[-1] != size:
        raise ValueError(
            f"{name} must have shape (..., {size}) holding {labels}, got shape {arr.shape}"
        )


def check_finite(arr: np.ndarray, name: str) -> None:
    """Raise unless every entry of ``arr`` is finite."""
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(
            f"{name} must be finite, got {arr[tuple(bad)]} at index {tuple(int(i) for i in bad)}"
        )


def check_params(params, per_vehicle: bool = False) -> None:
    """Raise unless ``params`` is a :class:`quad2d.Params`.

    Per-vehicle parameters (:meth:`quad2d.Params.per_vehicle`) are accepted only
    where ``per_vehicle`` is True (the simulator and the model); everything
    built for one vehicle refuses them.
    """
    from .params import Params

    if not isinstance(params, Params):
        raise ValueError(f"params must be a quad2d.Params, got {type(params).__name__}")
    n = params.n_vehicles
    if n is not None and not per_vehicle:
        raise ValueError(
            f"this function takes one vehicle's parameters, got per-vehicle parameters for {n} "
            "vehicles: pass params.vehicle(k)"
        )


def check_batch_params(params, batch: tuple, name: str = "x") -> None:
    """Raise unless per-vehicle ``params`` has one vehicle per entry of the batch shape ``batch``."""
    n = params.n_vehicles
    if n is not None and (not batch or batch[-1] != n):
        raise ValueError(
            f"per-vehicle parameters for {n} vehicles need {name} of shape (..., {n}, ...) "
            f"with one state per vehicle, got a batch of shape {batch}"
        )


def check_bool(value, name: str) -> bool:
    """Return ``value`` if it is True or False (Python or NumPy bool), else raise."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ValueError(f"{name} must be True or False, got {show(value)}")


def real_number(value, name: str, unit: str = "", low: float | None = None,
                inclusive: bool = True, what: str | None = None) -> float:
    """Return ``value`` as a finite float, or raise a ValueError naming ``name``.

    ``value`` must be a real number (not a bool, not a string), within the
    range of a float and finite; with ``low``, at least ``low`` (or above it,
    ``inclusive=False``).  ``what`` replaces the default description in the
    message (e.g. "a finite height").
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()  # a 0-d array holds one number
    ok = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    number = math.nan
    if ok:
        try:
            number = float(value)
        except OverflowError:
            ok = False
    ok = ok and math.isfinite(number)
    if ok and low is not None:
        ok = number >= low if inclusive else number > low
    if not ok:
        if what is None:
            what = "a finite real number"
            if low is not None:
                what = ("a finite positive number" if (low == 0.0 and not inclusive)
                        else f"a finite number {'>=' if inclusive else '>'} {low:g}")
        units = f" ({unit})" if unit else ""
        raise ValueError(f"{name} must be {what}{units}, got {show(value)}")
    return number


def positive_number(value, name: str, unit: str) -> float:
    """Return ``value`` as a float, or raise unless it is a finite real number > 0."""
    return real_number(value, name, unit, low=0.0, inclusive=False)


def whole_number(value, name: str, low: int = 1, high: int | None = None, what: str = "") -> int:
    """Return ``value`` as an int, or raise unless it is a whole number in ``[low, high]``.

    Python and NumPy integers are accepted, bools and floats are not.
    """
    ok = isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
    ok = ok and int(value) >= low and (high is None or int(value) <= high)
    if not ok:
        bound = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{name} must be a whole number {bound}{what}, got {show(value)}")
    return int(value)


def as_vector(value, size: int, name: str, labels: str, extra: str = "") -> np.ndarray:
    """Return ``value`` as a finite float array of shape (size,), or raise a ValueError.

    ``labels`` says what the entries are (e.g. :data:`STATE_LABELS`); ``extra``
    adds another accepted form to the message (e.g. ", or a dict by state name").
    """
    arr = as_float_array(value, name)
    if arr.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},) holding {labels}{extra}, got shape {arr.shape}")
    check_finite(arr, name)
    return arr


def as_input(u, name: str = "u") -> np.ndarray:
    """Return an input ``[u1, u2]`` (shape (..., 2), N) as a finite float array, or raise."""
    u = as_float_array(u, name)
    check_last_axis(u, 2, name, INPUT_LABELS)
    check_finite(u, name)
    return u


def as_states(value, name: str, batch_ok: bool = True) -> np.ndarray:
    """Return a state (6,) or, with ``batch_ok``, a batch (N, 6), as a finite float array, or raise."""
    arr = as_float_array(value, name)
    if arr.shape != (6,) and not (batch_ok and arr.ndim == 2 and arr.shape[1] == 6 and arr.shape[0] > 0):
        batch = " or (N, 6) for a batch" if batch_ok else ""
        raise ValueError(f"{name} must have shape (6,) holding {STATE_LABELS}{batch}, got shape {arr.shape}")
    check_finite(arr, name)
    return arr


def finite_result(value, name: str, given, what: str) -> float:
    """Return ``value`` (a number computed from argument ``name``) if finite, else raise.

    ``what`` says what overflowed (e.g. "the gain omega_pos**2").
    """
    if not math.isfinite(value):
        raise ValueError(f"{name} = {show(given)} is too large or too small: {what} overflows a float")
    return value


#: Largest seed the seeded functions take (NumPy's generators take any non-negative int; this bounds the text).
MAX_SEED = 2**63 - 1


def check_seed(value, name: str = "seed", purpose: str = "", high: int = MAX_SEED) -> int:
    """Return a seed as an int, or raise unless it is a whole number in ``[0, high]``.

    Python and NumPy integers are accepted, bools and floats are not (a seed
    of 1.7 is not silently 1).  ``purpose`` says what the seed is for, e.g.
    "the first start of the evaluation"; it goes into the message.
    """
    what = f" ({purpose})" if purpose else ""
    return whole_number(value, name, low=0, high=high, what=what)


def check_choice(value, name: str, options) -> str:
    """Return ``value`` if it is one of the strings ``options``, else raise naming them."""
    options = list(options)
    if not isinstance(value, str) or value not in options:
        raise ValueError(f"{name} must be one of {options}, got {show(value)}")
    return value


def check_fraction(value, name: str, what: str = "") -> float:
    """Return ``value`` as a float, or raise unless it is a finite real number in [0, 1]."""
    number = real_number(value, name, low=0.0, what=f"a number in [0, 1]{what}")
    if number > 1.0:
        raise ValueError(f"{name} must be a number in [0, 1]{what}, got {show(value)}")
    return number


def format_bytes(n: float) -> str:
    """``n`` bytes as text with a binary unit, e.g. ``format_bytes(3 * 2**30)`` is ``'3.0 GiB'``."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024 or unit == "PiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} PiB"  # pragma: no cover - the loop returns


def check_memory(nbytes: float, what: str, limit: float) -> None:
    """Raise unless ``nbytes`` (an estimate of what ``what`` would allocate, bytes) is at most ``limit``.

    Called before allocating, so that a request for more than the machine
    should give fails at once with the memory it names, not after swapping.
    """
    if not nbytes <= limit:
        raise ValueError(f"{what} would need about {format_bytes(nbytes)} of memory, more than the limit of "
                         f"{format_bytes(limit)}: ask for less")
