"""The decision vector's layout: the only place that knows where each variable lives.

A :class:`Layout` is an ordered set of named blocks, each a matrix of shape (rows, cols) stored
column-major, with bounds, an initial guess and a nominal scale (the NLP works on x / scale, so that
every variable is of order one). Transcriptions declare blocks by name and read them back by name;
nothing slices the vector by hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np


@dataclass
class Block:
    name: str
    shape: tuple[int, int]
    lb: np.ndarray
    ub: np.ndarray
    x0: np.ndarray
    scale: np.ndarray
    offset: int = 0

    @property
    def size(self) -> int:
        return self.shape[0] * self.shape[1]


def _full(value, shape) -> np.ndarray:
    """Broadcast a scalar, a (rows,) column profile or a full (rows, cols) array to shape."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and a.shape[0] == shape[0]:
        a = a[:, None]
    return np.broadcast_to(a, shape).astype(float).copy()


@dataclass
class Layout:
    """Named blocks of the decision vector."""

    blocks: dict[str, Block] = field(default_factory=dict)
    size: int = 0

    def add(self, name: str, shape, lb=-np.inf, ub=np.inf, x0=0.0, scale=1.0) -> Block:
        """Declare a block. ``lb``, ``ub``, ``x0``, ``scale`` broadcast to ``shape`` (physical units)."""
        if name in self.blocks:
            raise ValueError(f"block {name!r} declared twice")
        shape = (int(shape[0]), int(shape[1]) if len(shape) > 1 else 1)
        b = Block(name, shape, _full(lb, shape), _full(ub, shape), _full(x0, shape), _full(scale, shape), self.size)
        self.blocks[name] = b
        self.size += b.size
        return b

    def __contains__(self, name: str) -> bool:
        return name in self.blocks

    # --- symbolic ------------------------------------------------------------------------------------
    def symbols(self, x: ca.MX) -> dict[str, ca.MX]:
        """Physical-unit views of the scaled decision vector x, one matrix per block."""
        out = {}
        for b in self.blocks.values():
            xs = ca.reshape(x[b.offset:b.offset + b.size], b.shape[0], b.shape[1])
            out[b.name] = xs * ca.DM(b.scale)
        return out

    # --- numeric -------------------------------------------------------------------------------------
    def _vec(self, attr: str, scaled: bool = True) -> np.ndarray:
        parts = []
        for b in self.blocks.values():
            v = getattr(b, attr)
            parts.append((v / b.scale if scaled else v).ravel(order="F"))
        return np.concatenate(parts) if parts else np.zeros(0)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Scaled lower and upper bounds."""
        return self._vec("lb"), self._vec("ub")

    def initial(self) -> np.ndarray:
        """Scaled initial guess."""
        return self._vec("x0")

    def clipped(self, name: str, value) -> np.ndarray:
        """``value`` (physical) clipped to the bounds of block ``name``, in the block's shape."""
        b = self.blocks[name]
        return np.clip(_full(value, b.shape), b.lb, b.ub)

    def set_initial(self, name: str, value) -> None:
        b = self.blocks[name]
        b.x0 = _full(value, b.shape)

    def unpack(self, x) -> dict[str, np.ndarray]:
        """Scaled numeric vector -> physical blocks (arrays of each block's shape)."""
        x = np.asarray(x, dtype=float).ravel()
        return {b.name: (x[b.offset:b.offset + b.size].reshape(b.shape, order="F") * b.scale)
                for b in self.blocks.values()}

    def pack(self, values: dict[str, np.ndarray]) -> np.ndarray:
        """Physical blocks -> scaled vector; missing blocks take their initial guess."""
        parts = []
        for b in self.blocks.values():
            v = _full(values[b.name], b.shape) if b.name in values else b.x0
            parts.append((v / b.scale).ravel(order="F"))
        return np.concatenate(parts)
