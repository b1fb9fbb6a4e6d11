"""Thrust and the gyroscopic moments of the engines' rotors.

Thrust = throttle * max_thrust along the thrust axis, at the engine's point: on a component the thrust line
rotates with the local elastic rotation (Nguyen & Tuzcu 2009 eqs. 70-73; on an exact beam with the section: a
follower force), or stays fixed in the body axes (follows_structure = false).

A rotor spinning at constant speed relative to its mount has the angular momentum h_b = h * (thrust direction),
constant in the mount's section; Euler's equation for it, dH/dt = dh_b/dt|section + Omega x h_b = Omega x h_b
(Omega: the section's inertial angular velocity, omega + omega_el), is the moment the mount exerts on the rotor, so
the rotor's gyroscopic moment on the aircraft is M = -Omega x h_b (e.g. Meirovitch, Methods of Analytical Dynamics,
the gyrostat; Mardanpour et al. 2013 give each engine such an h). It does no work (M . Omega = 0). The rotor's mass
and transverse inertia are the engine's lumped mass. With follows_structure = false the rotor axis stays fixed in
the body axes: h_b constant there, Omega = omega."""

from __future__ import annotations

import casadi as ca
import numpy as np

from .base import PROPULSION, Assembly, ForcePart, dm


class Propulsion(ForcePart):
    @staticmethod
    def applies(spec) -> bool:
        return bool(spec.engines)

    def build(self, a: Assembly) -> None:
        st, thrust_loads = a.structure, a.loads[PROPULSION]
        for k, eng in enumerate(a.spec.engines):
            thrust = a.u[a.controls.index("throttle")] * eng.max_thrust
            axis = dm(eng.thrust_axis)
            h = eng.rotor_angular_momentum
            if eng.component is None:
                thrust_loads.force(thrust * axis, dm(eng.offset), np.zeros((3, st.n_q)))
                if h != 0.0:
                    thrust_loads.moment(-ca.cross(a.omega, h * axis), np.zeros((3, st.n_q)))
                continue
            pt = a.engine_point(k)
            ci = a.component_index(eng.component)
            direction = pt.rotate(eng.thrust_axis) if eng.follows_structure else axis
            thrust_loads.force(thrust * direction, pt.r, pt, ci)
            if h != 0.0:  # a rotor axis fixed in the body axes (follows_structure = false) turns with omega only
                Omega = a.omega + pt.angular_velocity(a.qd) if eng.follows_structure and st.n_q else a.omega
                thrust_loads.moment(-ca.cross(Omega, h * direction), pt, ci)
