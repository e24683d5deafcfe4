"""Small vector helpers of the mission loop's hot paths."""

from __future__ import annotations

import numpy as np


def norm(a: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis (np.linalg.norm costs more on small arrays)."""
    return np.sqrt(np.einsum("...i,...i->...", a, a))
