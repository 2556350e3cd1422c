"""A tiny stand-in for ``gymnasium.spaces.Box``, used when gymnasium is not importable."""

import numpy as np


class Box:
    """A box of vectors of ``dtype`` (float64 unless told): ``low <= x <= high`` element by
    element.

    ``low``/``high`` may hold ``-inf``/``inf`` for unbounded entries. Environments written in
    Python may use this class or gymnasium's Box: ncp reads only ``low`` and ``high``.
    """

    def __init__(self, low, high, shape=None, dtype=np.float64):
        if shape is not None:
            low = np.broadcast_to(np.asarray(low, dtype=dtype), shape)
            high = np.broadcast_to(np.asarray(high, dtype=dtype), shape)
        low, high = np.array(low, dtype=dtype), np.array(high, dtype=dtype)
        # ncp's observations and actions are vectors: a (2, 2) box is no vector of 4.
        for name, bound in (("low", low), ("high", high)):
            if bound.ndim > 1:
                raise ValueError(f"Box: {name} has shape {bound.shape}; ncp's spaces are flat "
                                 "vectors (one dimension)")
        self.low = low.reshape(-1)
        self.high = high.reshape(-1)
        if self.low.shape != self.high.shape:
            raise ValueError(f"Box: low has shape {self.low.shape}, high {self.high.shape}")
        if np.any(self.low > self.high):
            raise ValueError("Box: low must not exceed high")
        self.dtype = np.dtype(dtype)

    @property
    def shape(self):
        return self.low.shape

    def contains(self, x):
        # As gymnasium's Box: an array must cast safely to the dtype (a float64 array is not
        # in a float32 box); other sequences are converted.
        if isinstance(x, np.ndarray) and not np.can_cast(x.dtype, self.dtype):
            return False
        x = np.asarray(x, dtype=self.dtype)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def sample(self, rng=None):
        """Uniform inside finite bounds, standard normal along unbounded ones."""
        rng = np.random.default_rng() if rng is None else rng
        finite = np.isfinite(self.low) & np.isfinite(self.high)
        x = rng.standard_normal(self.shape)
        x[finite] = rng.uniform(self.low[finite], self.high[finite])
        return np.clip(x.astype(self.dtype), self.low, self.high)

    def __eq__(self, other):
        return (isinstance(other, Box) and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high))

    def __repr__(self):
        return f"Box({self.low}, {self.high}, shape={self.shape}, dtype={self.dtype})"
