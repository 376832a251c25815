"""One module per figure of the paper (and of its commented-out parts and our additions).

Each module has ``NAME`` (the file name), ``CAPTION`` (the paper's caption where it has
one) and ``make(results, summary, plan) -> matplotlib Figure``.
"""

from . import (
               fig1_displacements,
               fig2_velocities,
               fig3_traction,
               fig4_amplitude,
               fig5_width,
               fig6_collapse,
               fig7_contacts,
               fig_first_beads,
               fig_front_energy,
               fig_integrator_study,
               fig_integrators,
               fig_peaks_dt,
               fig_peaks_events,
)

FIGURES = (fig1_displacements, fig2_velocities, fig3_traction, fig4_amplitude, fig5_width,
           fig6_collapse, fig7_contacts, fig_front_energy, fig_first_beads, fig_integrators,
           fig_integrator_study, fig_peaks_dt, fig_peaks_events)

_MAKE_DOC = """Draw {name}: {caption}

Args:
    results: the reproduction's runs, {{run name: :class:`~granchain.Result`}}.
    summary: the reproduction's numbers (what summary.json holds), as a dict.
    plan: the :class:`~granchain.reproduce.plan.Plan` they were run from.

Returns:
    The matplotlib Figure.
"""
for _module in FIGURES:  # one protocol, one docstring: each figure's make says what it draws
    _module.make.__doc__ = _MAKE_DOC.format(name=_module.NAME, caption=_module.CAPTION)
