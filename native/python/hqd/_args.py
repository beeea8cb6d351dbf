"""Argument checks shared by the package's front (__init__.py) and its ctypes backend.

The pybind11 module would refuse a wrong type with a message that prints every overload and the
arrays passed; these give one line naming the argument instead, and never change a value
silently (a vertex 0.9 is not vertex 0).  Types: TypeError; values: the caller's InvalidInput.
"""

import numpy as np


def integer(name, x, bits=32):
    """x as an int: Python or NumPy integers only (not bool), within `bits` signed bits."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, np.integer)):
        raise TypeError("%s must be an integer, got %s" % (name, type(x).__name__))
    if not -(1 << (bits - 1)) <= int(x) < (1 << (bits - 1)):
        raise TypeError("%s = %d does not fit in %d bits" % (name, int(x), bits))
    return int(x)


def number(name, x):
    """x as a float: Python or NumPy numbers only (not bool, not str)."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise TypeError("%s must be a number, got %s" % (name, type(x).__name__))
    return float(x)


def string(name, x):
    if not isinstance(x, str):
        raise TypeError("%s must be a str, got %s" % (name, type(x).__name__))
    return x


def sequence(name, x):
    """x as a list, for arguments that hold one item per loop or pair (not a str or a scalar)."""
    if isinstance(x, (str, bytes, dict)) or not hasattr(x, "__iter__"):
        raise TypeError("%s must be a sequence, got %s" % (name, type(x).__name__))
    return list(x)


def index(name, x):
    """A vertex index: an integer, or a float or NumPy float whose value is one (5.0 from a float
    array; 5.5 is refused).  Must fit in 32 bits, as the library's indices do."""
    if isinstance(x, (float, np.floating)) and not isinstance(x, (bool, np.bool_)):
        if not (np.isfinite(x) and float(x).is_integer()):
            raise TypeError("%s must be an integer, got %r" % (name, float(x)))
        x = int(x)
    return integer(name, x, 32)
