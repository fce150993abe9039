"""Checks of the arrays the public functions take: dtypes and shapes here, values in
Rust (finite, non-zero directions, numbers in [0, 1)); both raise ValueError naming the
argument."""

import numpy as np


def _float_rows(name, value, widths):
    """`value` as a C-contiguous float64 array of shape (N, w) with w in `widths`, or (w,)
    for one row; returns (array, single_row)."""
    try:
        a = np.asarray(value)
    except Exception as error:  # ragged lists and the like
        raise ValueError(f"{name}: expected an array of numbers ({error})") from None
    if a.dtype.kind not in "fiu" or a.dtype == np.bool_:
        raise ValueError(f"{name}: expected a float array, got dtype {a.dtype}")
    single = a.ndim == 1
    if single:
        a = a[np.newaxis, :]
    if a.ndim != 2 or a.shape[1] not in widths:
        shapes = " or ".join(f"(N, {w})" for w in widths)
        raise ValueError(f"{name}: expected shape {shapes}, got {np.shape(value)}")
    return np.ascontiguousarray(a, dtype=np.float64), single


def directions(name, value):
    """(N, 3) or (3,) directions."""
    return _float_rows(name, value, (3,))


def rows(name, value, widths):
    """(N, w) or (w,) numbers, w in `widths`."""
    return _float_rows(name, value, widths)


def same_rows(**arrays):
    """Raise unless every array has the same number of rows."""
    counts = {name: len(a) for name, a in arrays.items()}
    if len(set(counts.values())) > 1:
        listed = ", ".join(f"{name} has {n}" for name, n in counts.items())
        raise ValueError(f"expected the same number of rows: {listed}")


def from_bytes(data, width, single):
    """float32 bytes as an (N, width) array, (N,) for width 1; one row drops the N."""
    out = np.frombuffer(data, dtype=np.float32).reshape(-1, width).copy()
    if width == 1:
        out = out[:, 0]
    return out[0] if single else out
