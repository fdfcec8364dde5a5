"""Periodic steady states of the gear model: harmonic balance on the C kernel's own equations
(alternating frequency-time), pseudo-arclength continuation in speed, Floquet stability
(docs/steady-state.md).

    from fmu_gearbox.physics.steady import frequency_response, steady_state

Modules: ``harmonics`` (the truncated series and its samples), ``system`` (the interface a model
offers), ``balance`` (the residual, its Jacobian, Newton), ``continuation`` (pseudo-arclength),
``floquet`` (monodromy and multipliers), ``gear`` (the gear model as a periodic system, the
common period), ``keyed`` (the model rebuilt per value of a gear-set key or the torque), ``oscillators`` (small systems with known answers), ``api`` (the records and
the functions above), ``checks`` (a Floquet verdict against the time domain: perturbation_growth), ``branching``
(the period-2T orbit at a period doubling: the switch and its branch), ``switching`` (its records:
switch_branch).
"""

from .api import (
                  FrequencyResponse,
                  SteadyOptions,
                  SteadyState,
                  TimeDomainResponse,
                  frequency_response,
                  parameter_response,
                  steady_state,
                  time_domain_response,
)
from .checks import perturbation_growth
from .switching import switch_branch

__all__ = ["FrequencyResponse", "SteadyOptions", "SteadyState", "TimeDomainResponse", "frequency_response",
           "parameter_response", "perturbation_growth", "steady_state", "switch_branch", "time_domain_response"]
