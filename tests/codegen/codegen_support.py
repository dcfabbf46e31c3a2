"""Reference models and helpers shared by the code-generation tests.

The graphs follow the core tests' reference models (``tests/support/reference_graphs.py``), plus a hanging mass
(a constant weight source) and a pendulum large enough to keep an implicit mass matrix.
"""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from reference_graphs import build, resistive_loop, rlc
from reference_graphs import pendulum as reference_pendulum
from reference_graphs import quarter_car as reference_quarter_car

from bondgraph import BondGraph


def quarter_car() -> BondGraph:
    return reference_quarter_car(tyre_force=True)


def dc_motor() -> BondGraph:
    return build(
        "dc_motor",
        {"Ra": 1.2, "La": 0.05, "Kt": 0.08, "J": 2e-3, "b": 1e-4},
        [("V", "Se", {"input": "V"}), ("circuit", "1", {}), ("ra", "R", {"resistance": "Ra"}),
         ("la", "I", {"inertia": "La"}), ("motor", "GY", {"modulus": "Kt"}), ("shaft", "1", {}),
         ("rotor", "I", {"inertia": "J"}), ("friction", "R", {"resistance": "b"}), ("load", "Se", {"input": "T_load"})],
        [("V", "circuit"), ("circuit", "ra"), ("circuit", "la"), ("circuit", "motor"), ("motor", "shaft"),
         ("shaft", "rotor"), ("shaft", "friction"), ("load", "shaft")],
        {"omega": ("flow", ("shaft", "rotor")), "current": ("flow", ("circuit", "la"))},
    )


def lever() -> BondGraph:
    return build(
        "lever",
        {"m": 3.0, "k": 1200.0, "n": -1.5},
        [("F", "Se", {"input": "F"}), ("mass_node", "1", {}), ("mass", "I", {"inertia": "m"}),
         ("lever", "TF", {"modulus": "n"}), ("spring_node", "1", {}), ("spring", "C", {"stiffness": "k"})],
        [("F", "mass_node"), ("mass_node", "mass"), ("mass_node", "lever"), ("lever", "spring_node"), ("spring_node", "spring")],
        {"spring_force": ("effort", ("spring_node", "spring")), "v": ("flow", ("mass_node", "mass"))},
    )


def tied_masses() -> BondGraph:
    return build(
        "tied",
        {"m1": 2.0, "m2": 3.0, "k": 500.0, "c": 4.0},
        [("F", "Se", {"input": "F"}), ("node", "1", {}), ("mass1", "I", {"inertia": "m1"}),
         ("mass2", "I", {"inertia": "m2"}), ("spring", "C", {"stiffness": "k"}), ("damper", "R", {"resistance": "c"})],
        [("F", "node"), ("node", "mass1"), ("node", "mass2"), ("node", "spring"), ("node", "damper")],
        {"a": ("derivative_of", "mass1"), "force_mass2": ("effort", ("node", "mass2"))},
    )


def driven_bar() -> BondGraph:
    """A flow source driving a dependent inertia: the u̇ term, removed by the state shift."""
    return build(
        "bar",
        {"m1": 2.0, "mb": 1.2, "k": 800.0},
        [("drive", "Sf", {"input": "u"}), ("half_u", "TF", {"modulus": 0.5}), ("centre", "0", {}),
         ("half_v", "TF", {"modulus": 0.5}), ("end", "1", {}), ("mass1", "I", {"inertia": "m1"}),
         ("spring", "C", {"stiffness": "k"}), ("bar", "I", {"inertia": "mb"})],
        [("drive", "half_u"), ("half_u", "centre"), ("end", "half_v"), ("half_v", "centre"), ("centre", "bar"),
         ("end", "mass1"), ("end", "spring")],
        {"x1": ("state", "spring"), "v1": ("flow", ("end", "mass1"))},
    )


def hanging_mass() -> BondGraph:
    """A mass on a spring under its weight: a constant source whose value follows from parameters."""
    g = build(
        "hanging",
        {"m": 2.5, "grav": 9.81, "k": 300.0, "c": 1.5},
        [("weight", "Se", {"value": "-m*grav"}), ("push", "Se", {"input": "F"}), ("node", "1", {}),
         ("mass", "I", {"inertia": "m"}), ("spring", "C", {"stiffness": "k"}), ("damper", "R", {"resistance": "c"})],
        [("weight", "node"), ("push", "node"), ("node", "mass"), ("node", "spring"), ("node", "damper")],
        {"z": ("displacement", "node"), "a": ("derivative_of", "mass")},
    )
    g.parameters["k"].unit = "N/m"
    return g


def pendulum(m=1.3, L=0.8, grav=9.81, c=0.2) -> BondGraph:
    """The shared reference pendulum with joint friction (c = 0.2 N m s by default here)."""
    return reference_pendulum(m, L, grav, c)


def big_pendulum() -> BondGraph:
    """The pendulum with a rigidly tied flywheel (dependent) and three oscillators: 8 states, so the
    nonlinear rates stay implicit (M ẋ = b, solved at run time)."""
    g = pendulum()
    g.name = "big_pendulum"
    g.parameter("J2", 0.4)
    g.add("flywheel", "I", inertia="J2")
    g.connect("joint", "flywheel")
    for i in range(3):
        g.parameter(f"k{i}", 100.0 * (i + 1))
        g.add(f"osc{i}", "1")
        g.add(f"mass{i}", "I", inertia=1.0 + i)
        g.add(f"spring{i}", "C", stiffness=f"k{i}")
        g.add(f"drive{i}", "Se", input="tau")
        for tail, head in [(f"drive{i}", f"osc{i}"), (f"osc{i}", f"mass{i}"), (f"osc{i}", f"spring{i}")]:
            g.connect(tail, head)
    return g


def driven_mass() -> BondGraph:
    """The force on a velocity-driven mass as output: improper (needs the rate of the input)."""
    return build(
        "driven_mass", {"m": 2.0, "k": 10.0},
        [("drive", "Sf", {"input": "u"}), ("node", "1", {}), ("mass", "I", {"inertia": "m"}),
         ("link", "0", {}), ("spring", "C", {"stiffness": "k"}), ("other", "1", {}), ("m2", "I", {"inertia": 1.0})],
        [("drive", "node"), ("node", "mass"), ("node", "link"), ("link", "spring"), ("link", "other"), ("other", "m2")],
        {"force": ("effort", ("node", "mass"))},
    )


LINEAR = {
    "rlc": rlc, "quarter_car": quarter_car, "dc_motor": dc_motor, "lever": lever, "tied": tied_masses,
    "bar": driven_bar, "loop": resistive_loop, "hanging": hanging_mass,
}
NONLINEAR = {"pendulum": pendulum, "big_pendulum": big_pendulum}
MODELS = {**LINEAR, **NONLINEAR}


def overrides(graph: BondGraph) -> dict[str, float]:
    """Every parameter changed by a different positive factor (keeps signs, so no loop turns singular)."""
    return {name: p.default * (1.3 + 0.11 * i) for i, (name, p) in enumerate(graph.parameters.items())}


# ------------------------------------------------------------------------------- running code
ISOLATED = """
import json, sys
for blocked in ("sympy", "bondgraph", "codegen", "scipy", "control"):
    sys.modules[blocked] = None
sys.path.insert(0, sys.argv[1])
import importlib
module = importlib.import_module(sys.argv[2])
"""


def run_isolated(directory: Path, module: str, script: str, data=None, cwd: Path | None = None):
    """Run ``script`` in a fresh interpreter where sympy and bondgraph cannot be imported, with the
    generated ``module`` imported; ``data`` goes in as ``DATA`` (JSON); the script prints JSON."""
    code = ISOLATED + f"DATA = json.loads({json.dumps(json.dumps(data))})\n" + script
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    result = subprocess.run(
        [sys.executable, "-c", code, str(directory), module], capture_output=True, text=True, timeout=120,
        cwd=cwd or directory, env=env,
    )
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def compile_c(source: Path, out: Path) -> ctypes.CDLL:
    """Compile a generated C file into a shared library (strict C99, warnings are errors)."""
    compiler = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if compiler is None:
        pytest.skip("no C compiler (cc) installed")
    command = [compiler, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC",
               str(source), "-o", str(out), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return ctypes.CDLL(str(out))


def c_names(library: ctypes.CDLL, symbol: str, count: int) -> list[str]:
    table = (ctypes.c_char_p * (count + 1)).in_dll(library, symbol)
    assert table[count] is None
    return [table[i].decode("utf-8") for i in range(count)]


def octave() -> str:
    found = shutil.which("octave-cli") or shutil.which("octave")
    if found is None:
        pytest.skip("GNU Octave is not installed (apt-get install octave)")
    return found


def run_octave(directory: Path, script: str) -> list[str]:
    """Run Octave code in ``directory``; returns the lines it printed."""
    result = subprocess.run(
        [octave(), "--no-gui", "--norc", "--quiet", "--no-history", "--eval", script],
        capture_output=True, text=True, timeout=300, cwd=directory,
    )
    assert result.returncode == 0, result.stderr + result.stdout
    return result.stdout.splitlines()


def assert_close(actual, expected, rtol=1e-12, what=""):
    """Elementwise relative agreement, with an absolute floor relative to the matrix's scale."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, (what, actual.shape, expected.shape)
    scale = np.max(np.abs(expected)) if expected.size else 0.0
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale, err_msg=what)


def finite_difference_linearisation(equations, x0, u0, params=None, step=1e-6):
    """``A, B, C, D`` of a NonlinearEquations about ``(x0, u0)`` by central differences."""
    x0, u0 = np.asarray(x0, dtype=float), np.asarray(u0, dtype=float)

    def jacobian(function, point, other, wrt_x):
        columns = []
        for j in range(point.size):
            delta = np.zeros(point.size)
            delta[j] = step * max(1.0, abs(point[j]))
            plus = function(0.0, point + delta, other, params) if wrt_x else function(0.0, other, point + delta, params)
            minus = function(0.0, point - delta, other, params) if wrt_x else function(0.0, other, point - delta, params)
            columns.append((plus - minus) / (2 * delta[j]))
        return np.array(columns).T.reshape(-1, point.size)

    A = jacobian(equations.rhs, x0, u0, True)
    B = jacobian(equations.rhs, u0, x0, False)
    C = jacobian(equations.output, x0, u0, True)
    D = jacobian(equations.output, u0, x0, False)
    return A, B, C, D


OPERATING_POINTS = [(0.4, -0.3), (2.2, 0.7)]
"""(state value, input value) pairs about which nonlinear models are linearised in the tests."""
