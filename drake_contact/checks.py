"""Parameter checks shared by the law, the scenarios and the systems.

Each check raises ``ValueError`` whose message names the parameter, the value it was given and the
range that is allowed, so a bad scenario is rejected before any simulation starts.
"""

import math

import numpy as np


def _fmt(value) -> str:
    if isinstance(value, list | tuple | dict) and len(repr(value)) <= 200:
        return " ".join(repr(value).split())  # as the user wrote it (YAML's lists are lists)
    try:
        array = np.asarray(value)
    except ValueError:  # ragged
        return " ".join(repr(value).split())
    if array.ndim == 0:
        return repr(value)
    text = np.array2string(array, separator=", ", precision=6, max_line_width=10_000)
    return " ".join(text.split())  # one line, so a CLI can print it as one


def fail(name: str, value, allowed: str):
    raise ValueError(f"{name} = {_fmt(value)} is invalid: allowed {allowed}")


def finite_scalar(name: str, value) -> float:
    if isinstance(value, str | bytes | bool | np.bool_):  # float("8") and float(True) work
        fail(name, value, "a finite real number")
    try:
        number = float(value)
    except (TypeError, ValueError):
        fail(name, value, "a finite real number")
    if not math.isfinite(number):
        fail(name, value, "a finite real number")
    return number


def positive(name: str, value) -> float:
    number = finite_scalar(name, value)
    if not number > 0.0:
        fail(name, value, "> 0")
    return number


def nonnegative(name: str, value) -> float:
    number = finite_scalar(name, value)
    if not number >= 0.0:
        fail(name, value, ">= 0")
    return number


def nonpositive(name: str, value) -> float:
    number = finite_scalar(name, value)
    if not number <= 0.0:
        fail(name, value, "<= 0")
    return number


def _float_array(name: str, value, allowed: str) -> np.ndarray:
    """``value`` as a float array (``value`` itself when it is one), or a ValueError naming ``name``
    with ``allowed``: text and mappings are refused before numpy reads them as a 0-d object."""
    if isinstance(value, str | bytes | dict):
        fail(name, value, allowed)
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        fail(name, value, allowed)


def vector(name: str, value, dim: int | None = None) -> np.ndarray:
    """A finite 1-D float vector, of dimension ``dim`` when given (``dim`` >= 2 otherwise)."""
    array = _float_array(name, value, f"a vector of {dim or 'd >= 2'} finite numbers").copy()
    if array.ndim != 1 or (dim is not None and array.shape[0] != dim):
        fail(name, value, f"a vector of {dim} finite numbers" if dim else "a 1-D vector")
    if dim is None and array.shape[0] < 2:
        fail(name, value, "a vector of dimension d >= 2")
    if not np.all(np.isfinite(array)):
        fail(name, value, "finite entries (no NaN or inf)")
    return array


def states(d: int, **arrays) -> tuple:
    """Each array (d,) or (N, d) of finite numbers, all of the first's shape; returns it. The
    law's and the nominal DS's state arguments (``x``, ``xdot``, ...), named in order."""
    shape, first = None, next(iter(arrays), None)
    for name, value in arrays.items():
        array = _float_array(name, value, f"finite numbers of shape ({d},) or (N, {d})")
        if array.ndim not in (1, 2) or array.shape[-1] != d or not np.isfinite(array).all():
            fail(name, value, f"finite numbers of shape ({d},) or (N, {d})")
        if shape is not None and array.shape != shape:
            fail(name, value, f"the shape of {first}, {shape}")
        shape = array.shape
    return shape


def spd_matrix(name: str, value, dim: int) -> np.ndarray:
    """A finite, symmetric, positive definite ``dim`` x ``dim`` matrix."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        fail(name, value, f"a {dim}x{dim} symmetric positive definite matrix")
    if array.shape != (dim, dim) or not np.all(np.isfinite(array)):
        fail(name, value, f"a finite {dim}x{dim} symmetric positive definite matrix")
    if not np.allclose(array, array.T, rtol=1e-12, atol=1e-12 * np.abs(array).max()):
        fail(name, value, "a symmetric matrix (Sigma = Sigma^T)")
    if np.linalg.eigvalsh(array).min() <= 0.0:
        fail(name, value, "a positive definite matrix (all eigenvalues > 0)")
    return array


def choice(name: str, value, allowed: tuple) -> str:
    if value not in allowed:
        fail(name, value, "one of " + ", ".join(repr(a) for a in allowed))
    return value
