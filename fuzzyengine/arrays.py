"""The array types of the package, one name per meaning.

Shapes are documented where arrays are made (the compiled tables, the simulator's state); these
names say only what the elements are.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[Any]
"""Any dtype: compiled tables that hold real values and indices side by side, and values whose
dtype follows the caller's inputs."""
FloatArray = NDArray[np.float64]
"""Real numbers: poses, readings, memberships, weights, actions."""
