"""Reference bond graphs shared by the core and the code-generation tests.

Each is written from the physics of a textbook system, not from the code under test.
"""

from __future__ import annotations

from bondgraph import BondGraph


def build(name: str, parameters: dict, elements: list, bonds: list, outputs: dict | None = None) -> BondGraph:
    """A graph from lists: ``parameters`` name → value, ``elements`` (name, kind, attributes),
    ``bonds`` (tail, head), ``outputs`` name → (kind, target)."""
    g = BondGraph(name)
    for key, value in parameters.items():
        g.parameter(key, value)
    for element_name, kind, attributes in elements:
        g.add(element_name, kind, **attributes)
    for tail, head in bonds:
        g.connect(tail, head)
    for key, (kind, target) in (outputs or {}).items():
        g.output(key, kind, target)
    return g


def pendulum(m: float = 1.3, L: float = 0.8, grav: float = 9.81, c: float = 0.0) -> BondGraph:
    """Point mass m (kg) on a massless rod L (m): joint rate θ̇, inertia m L², gravity through
    MTF(L sin θ), viscous joint friction c (N m s), an input torque ``tau`` (N m)."""
    g = BondGraph("pendulum")
    g.parameter("m", m, unit="kg")
    g.parameter("L", L, unit="m")
    g.parameter("grav", grav, unit="m/s^2")
    g.parameter("c", c)
    g.add("joint", "1")
    g.add("inertia", "I", inertia="m*L**2")
    g.add("friction", "R", resistance="c")
    g.signal("theta", "displacement", "joint")
    g.add("arm", "MTF", modulus="L*sin(theta)")
    g.add("vertical", "1")
    g.add("weight", "Se", value="-m*grav")
    g.add("torque", "Se", input="tau")
    for tail, head in [("torque", "joint"), ("joint", "inertia"), ("joint", "friction"), ("joint", "arm"),
                       ("arm", "vertical"), ("weight", "vertical")]:
        g.connect(tail, head)
    g.output("angle", "displacement", "joint")
    g.output("alpha", "derivative_of", "joint")
    return g
