"""Validation of user input: one place for shape, sign and finiteness checks.

Each check raises :class:`qsgran.errors.InputError` naming the parameter.
"""
import numpy as np

from .errors import InputError


def as_array(value, name, shape=None, dtype=np.float64):
    """Return ``value`` as a C-contiguous array, checking shape and finiteness.

    Parameters
    ----------
    value : array_like
    name : str
        Parameter name quoted in the error message.
    shape : tuple of (int or None), optional
        Expected shape; ``None`` entries match any length.

    Examples
    --------
    >>> as_array([1.0, 2.0], "radii", shape=(None,)).shape
    (2,)
    """
    try:
        arr = np.ascontiguousarray(value, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: cannot convert to an array of {np.dtype(dtype)} ({exc})") from None
    if shape is not None:
        ok = arr.ndim == len(shape) and all(s is None or s == n for s, n in zip(shape, arr.shape))
        if not ok:
            want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
            raise InputError(f"{name}: expected shape {want}, got {arr.shape}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: contains NaN or infinite values; pass finite numbers")
    return arr


def positive(value, name, allow_zero=False, allow_inf=False):
    """Return ``float(value)`` after checking it is positive (or zero) and finite."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, got {value!r}") from None
    if np.isnan(x) or (np.isinf(x) and not allow_inf):
        raise InputError(f"{name}: must be finite, got {x}")
    if x < 0 or (x == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{name}: must be {bound}, got {x}")
    return x


def dimension(d, name="d"):
    """Check the space dimension is 2 (disks) or 3 (spheres)."""
    if d not in (2, 3):
        raise InputError(f"{name}: the dimension must be 2 (disks) or 3 (spheres), got {d}")
    return int(d)
