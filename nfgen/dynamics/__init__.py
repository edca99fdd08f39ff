"""Stage 2b of the pipeline: the plant of the second-order system (11), M(q) qddot +
C(q, qdot) qdot + g(q) = u, from the spec's `dynamics:` section.

`build_plant(spec, geometry)` returns a `Plant`: the mass matrix M(q), the gravity torque g(q)
and the Coriolis and centrifugal vector C(q, qdot) qdot, each in named intermediates (layers,
as the geometry's), for the generated `mass_matrix`, `gravity_torque`, `coriolis`, and the
energy eta = Kp phi + 1/2 qdot^T M qdot of (14) with its safe set E of (15).  A chain's come
from the composite-rigid-body algorithm and a recursive Newton-Euler pass (`chain`), a free
body's from its pose chart (`free_body`), joints measured directly have a constant M.
"""

from __future__ import annotations

import sympy as sp

from nfgen.dynamics.chain import chain_plant
from nfgen.dynamics.free_body import free_body_plant
from nfgen.dynamics.plant import Named, Plant, body_inertia, world_inertia
from nfgen.symbolic import constant_matrix, symbols


def build_plant(spec, geometry) -> Plant | None:
    """The plant of ``spec`` (None without `dynamics:`)."""
    if spec.dynamics is None:
        return None
    kind = spec.configuration.kind
    qd = symbols("qd", geometry.nq)
    if kind == "chain":
        return chain_plant(spec, geometry.q, qd)
    if kind in ("se2", "se3"):
        return free_body_plant(spec, geometry, qd)
    M = constant_matrix(spec.dynamics.mass_matrix)
    n = geometry.nq
    return Plant(qd=qd, layers=(), mass_layers=(), mass_matrix=M, gravity_layers=(), gravity=(sp.Integer(0),) * n,
                 velocity_layers=(),
                 coriolis=(sp.Integer(0),) * n, reflected=(0.0,) * n, viscous=(0.0,) * n)


__all__ = ["Named", "Plant", "body_inertia", "build_plant", "world_inertia"]
