"""Work grows linearly with the model: Python function calls per bond are the same at 4× the size.

Wall-clock time is machine-dependent (and measured by ``benchmarks/run_all.py``, never asserted
here); the number of Python-level calls is not. A stage that rescans the graph per bond (a
quadratic algorithm) multiplies its calls per bond by the size ratio and fails these tests.
"""

from __future__ import annotations

import cProfile
import pstats

import pytest

from bondgraph import BondGraph, Formulation, LinearModel, assign_causality


def chain(n: int, loops: bool, rigid: bool) -> BondGraph:
    """``n`` masses in a row, spring + damper between neighbours (dampers in an R-loop if ``loops``,
    a second mass on every other node if ``rigid``), a force on the last."""
    g = BondGraph("chain")
    g.parameter("m", 1.0)
    g.parameter("k", 1000.0)
    g.parameter("c", 2.0)
    g.add("F", "Se", input="F")
    for i in range(n):
        g.add(f"v{i}", "1")
        g.add(f"m{i}", "I", inertia="m")
        g.connect(f"v{i}", f"m{i}")
        if rigid and i % 2:
            g.add(f"m{i}b", "I", inertia="m")
            g.connect(f"v{i}", f"m{i}b")
        if i:
            for name, kind, attrs in [(f"l{i}", "0", {}), (f"r{i}", "1", {}), (f"k{i}", "C", {"stiffness": "k"}),
                                      (f"c{i}", "R", {"resistance": "c"})]:
                g.add(name, kind, **attrs)
            g.connect(f"v{i - 1}", f"l{i}")
            g.connect(f"l{i}", f"v{i}")
            g.connect(f"l{i}", f"r{i}")
            g.connect(f"r{i}", f"k{i}")
            if loops:
                g.add(f"s{i}", "0")
                g.add(f"cs{i}", "R", resistance="c")
                g.add(f"t{i}", "1")
                g.add(f"ct{i}", "R", resistance="c")
                for a, b in [(f"r{i}", f"s{i}"), (f"s{i}", f"cs{i}"), (f"s{i}", f"t{i}"), (f"t{i}", f"ct{i}"), (f"t{i}", f"c{i}")]:
                    g.connect(a, b)
            else:
                g.connect(f"r{i}", f"c{i}")
    g.connect("F", f"v{n - 1}")
    return g


def calls_per_bond(n: int, loops: bool, rigid: bool, stage: str) -> float:
    g = chain(n, loops, rigid)
    causality = assign_causality(g) if stage != "causality" else None
    formulation = Formulation(g, causality) if stage in ("numeric", "symbolic") else None
    run = {
        "causality": lambda: assign_causality(g),
        "formulation": lambda: Formulation(g, causality),
        "numeric": lambda: LinearModel.from_equations(formulation.numeric()),
        "symbolic": lambda: formulation.symbolic(),
    }[stage]
    profile = cProfile.Profile()
    profile.runcall(run)
    return pstats.Stats(profile).total_calls / len(g.bonds)


@pytest.mark.parametrize("stage", ["causality", "formulation", "numeric", "symbolic"])
@pytest.mark.parametrize("loops, rigid", [(False, False), (True, False), (False, True)], ids=["plain", "loop", "rigid"])
def test_calls_per_bond_do_not_grow_with_size(stage, loops, rigid):
    # both sizes above DENSE_LIMIT states (the sparse path), and large enough that fixed costs
    # (imports, compiling the coefficient table) are small against the per-bond work
    small, large = calls_per_bond(400, loops, rigid, stage), calls_per_bond(1600, loops, rigid, stage)
    assert large <= 1.05 * small, f"{stage}: {small:.1f} calls per bond at 400 masses, {large:.1f} at 1600"
