"""Integrators, physics formulas and point-mass simulation (Appendix B.7, B.8.2).

Numerical integration of ordinary differential equations, Parent's B.8.2-B.8.3
------------------------------------------------------------------------------
``MethodInfo``, ``METHODS``, ``FIRST_ORDER_METHODS``, ``SECOND_ORDER_METHODS``,
``Trajectory``, ``SecondOrderTrajectory``, ``step``, ``integrate``,
``SecondOrderIntegrator``, ``integrate_second_order``, ``step_count``

Closed forms of Parent's physics primer, Appendix B.7
-----------------------------------------------------
``GRAVITATIONAL_CONSTANT``, ``STANDARD_GRAVITY``, ``CircularMotion``,
``circular_motion``, ``centripetal_acceleration``, ``centripetal_force``,
``centrifugal_force``, ``gravitational_force``, ``orbital_speed``,
``projectile``, ``stokes_drag_coefficient``, ``terminal_velocity``,
``stokes_fall``, ``damping_regime``, ``damped_oscillator``, ``kinetic_energy``,
``potential_energy``, ``spring_potential_energy``, ``work``, ``momentum``,
``collide``, ``box_inertia``, ``sphere_inertia``, ``parallel_axis``,
``rotate_inertia``, ``MassProperties``, ``mesh_mass_properties``

Point-mass simulation for baking location keys (B.7 forces, B.8 integrators)
----------------------------------------------------------------------------
``SimulationResult``, ``simulate_point_masses``, ``point_mass_energy``

Examples
--------
>>> from animtools import dynamics
>>> [name for name, info in dynamics.METHODS.items() if info.symplectic]
['semi_implicit_euler', 'verlet', 'leapfrog']
>>> dynamics.SECOND_ORDER_METHODS == tuple(dynamics.METHODS)
True
"""

# Each private module lists its public names in its __all__; the package re-exports them.
from . import _integrators, _physics, _point_masses
from ._integrators import *  # noqa: F403
from ._physics import *  # noqa: F403
from ._point_masses import *  # noqa: F403

__all__ = [*_integrators.__all__, *_physics.__all__, *_point_masses.__all__]
