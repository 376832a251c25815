"""Analysis: pure functions of results and parameters, each documented with its definition."""

from .normal_modes import harmonic_chain_displacements as harmonic_chain_displacements
from .normal_modes import harmonic_chain_frequencies as harmonic_chain_frequencies
from .normal_modes import harmonic_chain_modes as harmonic_chain_modes
