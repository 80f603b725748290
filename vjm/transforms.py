"""Elementary homogeneous transforms and their derivatives, vectorised over joint values.

``Tx, Ty, Tz`` translate along, ``Rx, Ry, Rz`` rotate about a coordinate axis
of the current frame (paper eqs. 1, 6, 7). Every function takes joint values of
any shape ``(...)`` (m or rad) and returns matrices of shape ``(..., 4, 4)``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from msa_core.errors import ModelError

__all__ = [
    "Axis",
    "AXES",
    "transform",
    "derivative",
    "Tx",
    "Ty",
    "Tz",
    "Rx",
    "Ry",
    "Rz",
]

Axis = Literal["tx", "ty", "tz", "rx", "ry", "rz"]
AXES: tuple[str, ...] = get_args(Axis)
"""Elementary motions: translations then rotations along/about x, y, z."""


def _parse(axis: str) -> tuple[bool, int]:
    if axis not in AXES:
        raise ModelError(f"axis must be one of {', '.join(AXES)}; got {axis!r}")
    return axis[0] == "r", "xyz".index(axis[1])


def transform(axis: str, q: ArrayLike) -> NDArray[np.float64]:
    """Homogeneous transform of the elementary motion ``axis`` by ``q``.

    Parameters
    ----------
    axis : {"tx", "ty", "tz", "rx", "ry", "rz"}
    q : array_like, shape (...)
        Translation (m) or rotation angle (rad, right-handed).

    Returns
    -------
    ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> transform("ry", np.pi / 2)[:3, 0].round(12)  # x turns into -z
    array([ 0.,  0., -1.])
    """
    rotation, k = _parse(axis)
    q = np.asarray(q, dtype=float)
    out = np.broadcast_to(np.eye(4), q.shape + (4, 4)).copy()
    if rotation:
        i, j = (k + 1) % 3, (k + 2) % 3
        c, s = np.cos(q), np.sin(q)
        out[..., i, i], out[..., i, j], out[..., j, i], out[..., j, j] = c, -s, s, c
    else:
        out[..., k, 3] = q
    return out


def derivative(axis: str, q: ArrayLike) -> NDArray[np.float64]:
    """Derivative ``d transform(axis, q) / dq``, shape ``(..., 4, 4)``.

    Parameters
    ----------
    axis : {"tx", "ty", "tz", "rx", "ry", "rz"}
    q : array_like, shape (...)
        Translation (m) or rotation angle (rad).
    """
    rotation, k = _parse(axis)
    q = np.asarray(q, dtype=float)
    out = np.zeros(q.shape + (4, 4))
    if rotation:
        i, j = (k + 1) % 3, (k + 2) % 3
        c, s = np.cos(q), np.sin(q)
        out[..., i, i], out[..., i, j], out[..., j, i], out[..., j, j] = -s, -c, c, -s
    else:
        out[..., k, 3] = 1.0
    return out


def _named(axis: str) -> Callable[[ArrayLike], NDArray[np.float64]]:
    motion = "Rotation about" if axis[0] == "r" else "Translation along"

    def elementary(q: ArrayLike) -> NDArray[np.float64]:
        return transform(axis, q)

    elementary.__name__ = elementary.__qualname__ = axis.capitalize()
    elementary.__doc__ = (
        f"{motion} the current {axis[1]} axis by ``q`` (m or rad): "
        f"``transform({axis!r}, q)``, shape (..., 4, 4)."
    )
    return elementary


Tx, Ty, Tz, Rx, Ry, Rz = (_named(axis) for axis in AXES)
