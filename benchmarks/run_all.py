"""The benchmark suite: mass chains against BondGraphTools, ``bondgraph`` (PyPI) and hand numpy; the coach.

    python benchmarks/run_all.py [--quick] [--cap SECONDS] [--json out.json] [--plot out.png]

Runs from a clean checkout: the repository root is put first on ``sys.path`` (and the drivers
do the same), and the competitors' virtual environments are made under ``benchmarks/.venvs/``
(``python3 -m venv`` + ``pip install``) the first time; where one cannot be installed the run
says so and goes on without it.

Every measurement is one subprocess (``benchmarks/competitors/*.py``), so peak memory
(``ru_maxrss``) is that measurement's alone and a slow tool can be killed at the per-size time
cap (``--cap``, default 60 s): that size is recorded as ``> cap`` and the series stops there.
On a 2-core machine shared with other work, dense LAPACK calls with two BLAS threads slow down
several-fold when the other core is busy; ``--blas-threads 1`` steadies those figures.

Sections
--------
1. Chains (``benchmarks/chains.py``: plain, rigid = derivative causality, loop = algebraic
   loops), N = 10 … 10 000 masses: time to build, assign causality, derive equations, get
   numeric matrices, and symbolic matrices; peak memory; every tool's frequency response
   a_first/F checked against the hand numpy model at four frequencies (N ≤ 200).
2. Causality alone, 10³ … 10⁵ bonds.
3. The ICF coach: to numeric state space, to symbolic matrices, to generated code, the ride
   report end to end.
4. The coach's frequency response, 2 000 frequencies × 16 inputs, against python-control; the
   whole PSD + weighting pipeline.
5. The issue's targets, met or missed.

Writes the JSON (default ``benchmarks/results/results.json``) and a log-log scaling plot
(default ``benchmarks/results/scaling.png``). Times are wall-clock seconds on this machine (other
work on it shows up as noise); nothing here is asserted by tests.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import queue
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

BENCH = ROOT / "benchmarks"
DRIVERS = BENCH / "competitors"
VENVS = BENCH / ".venvs"
WIRE = "@@"

SIZES = [10, 20, 40, 50, 100, 200, 500, 1000, 10000]
QUICK_SIZES = [10, 40, 200, 1000]
VARIANTS = ("plain", "rigid", "loop")
CHECK_MAX_N = 200

COMPETITORS = {
    # key: (label, venv folder, pip requirements, import to test, driver, stages)
    "bgt": ("BondGraphTools", "bgt", ["bondgraphtools"], "BondGraphTools", "bgt_chain.py", ["build", "derive", "numeric"]),
    "pypi": ("bondgraph (PyPI)", "bondgraph", ["bondgraph", "numpy"], "bondgraph.core", "pypi_bondgraph_chain.py",
             ["build", "causality", "derive", "numeric"]),
}
OURS_NUMERIC = ["build", "causality", "formulate", "numeric", "explicit"]
OURS_SYMBOLIC = ["build", "causality", "formulate", "symbolic"]
NUMPY_STAGES = ["assemble", "state space"]


def say(text: str = "") -> None:
    print(text, flush=True)


# ---------------------------------------------------------------------- subprocess protocol
BLAS_THREADS: int | None = None  # --blas-threads


def _clean_env() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP")}
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["MPLBACKEND"] = "Agg"
    if BLAS_THREADS:
        env["OPENBLAS_NUM_THREADS"] = env["OMP_NUM_THREADS"] = env["MKL_NUM_THREADS"] = str(BLAS_THREADS)
    return env


def run_driver(python: str, script: str, arguments: list[str], cap: float, memory_gb: float) -> dict:
    """Run one driver; keep every ``@@`` record it printed; kill its process group at ``cap``."""
    limit = int(memory_gb * 2**30)

    def limits() -> None:  # in the child: an address-space ceiling, so one runaway size cannot take the machine
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="bench_") as cwd:
        process = subprocess.Popen(
            [python, "-s", str(DRIVERS / script), *arguments], cwd=cwd, env=_clean_env(), text=True,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, preexec_fn=limits,
        )
        lines: queue.Queue = queue.Queue()
        errors: list[str] = []
        threading.Thread(target=lambda: [lines.put(line) for line in process.stdout] and None, daemon=True).start()
        threading.Thread(target=lambda: errors.extend(process.stderr), daemon=True).start()
        records, timed_out = [], False
        deadline = start + cap
        while True:
            try:
                line = lines.get(timeout=0.05)
                if line.startswith(WIRE):
                    records.append(json.loads(line[len(WIRE):]))
                continue
            except queue.Empty:
                pass
            if process.poll() is not None and lines.empty():
                break
            if time.perf_counter() > deadline:
                timed_out = True
                try:
                    os.killpg(process.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                process.wait()
                break
        process.wait()
        time.sleep(0.05)
        while not lines.empty():
            line = lines.get()
            if line.startswith(WIRE):
                records.append(json.loads(line[len(WIRE):]))
    wall = time.perf_counter() - start
    stages = {r["stage"]: r for r in records if "stage" in r}
    done = next((r for r in records if r.get("done")), None)
    error = next((r["error"] for r in records if "error" in r), None)
    if timed_out:
        status = "timeout"
    elif error:
        status = "failed"
    elif done is None:
        status = "crashed"
        error = ("".join(errors)[-600:] or f"exit status {process.returncode}").strip()
    else:
        status = "ok"
    return {"status": status, "stages": stages, "info": done or {}, "error": error, "wall_s": wall,
            "returncode": process.returncode}


# ---------------------------------------------------------------------- competitors' venvs
def ensure_venv(key: str) -> tuple[str | None, str]:
    """Python of the competitor's venv (made and installed when missing), or None and the reason."""
    label, folder, requirements, module, _, _ = COMPETITORS[key]
    path = VENVS / folder
    python = path / "bin" / "python"
    probe = [str(python), "-s", "-c", f"import warnings; warnings.filterwarnings('ignore'); import {module}"]

    def importable() -> bool:
        if not python.exists():
            return False
        return subprocess.run(probe, capture_output=True, env=_clean_env(), cwd=tempfile.gettempdir()).returncode == 0

    if importable():
        return str(python), "ready"
    say(f"  setting up {label}: python3 -m venv {os.path.relpath(path, ROOT)} && pip install {' '.join(requirements)} …")
    try:
        if not python.exists():
            if path.exists():
                shutil.rmtree(path)
            subprocess.run([sys.executable, "-m", "venv", str(path)], check=True, capture_output=True, text=True, timeout=300)
        pip = subprocess.run(
            [str(python), "-m", "pip", "install", "--disable-pip-version-check", "-q", *requirements],
            capture_output=True, text=True, timeout=1800, env=_clean_env(),
        )
    except (subprocess.SubprocessError, OSError) as exc:
        return None, f"could not create the venv for {label}: {exc}"
    if pip.returncode != 0:
        tail = " | ".join(line for line in pip.stderr.strip().splitlines() if "WARNING" not in line)[-500:]
        return None, f"pip install {' '.join(requirements)} failed (exit {pip.returncode}): {tail}"
    if not importable():
        return None, f"{label} installed but `import {module}` fails in {path}"
    return str(python), "installed"


# ---------------------------------------------------------------------- series
def repeats(n: int, fast: bool) -> int:
    if not fast:
        return 1
    # medians: small sizes take milliseconds and other work on the machine shows; the largest
    # still gets three samples, so one disturbed run cannot make or break a scaling target
    return 11 if n <= 50 else 5 if n <= 1000 else 3


def series(label, python, script, variant, sizes, cap, memory_gb, mode=None, fast=False) -> list[dict]:
    rows = []
    stopped = None
    for n in sizes:
        if stopped:
            rows.append({"n": n, "status": "not run", "note": stopped})
            continue
        arguments = ["--variant", variant, "--n", str(n), "--repeat", str(repeats(n, fast))]
        if mode:
            arguments += ["--mode", mode]
        if n <= CHECK_MAX_N:
            arguments.append("--check")
        result = run_driver(python, script, arguments, cap, memory_gb)
        result["n"] = n
        rows.append(result)
        total = sum(r.get("seconds", 0.0) for r in result["stages"].values())
        shown = {"ok": f"{total:.4g} s", "timeout": f"> cap ({cap:g} s)", "failed": "failed", "crashed": "crashed"}[result["status"]]
        say(f"  {label:<22} {variant:<6} N={n:<6} {shown}" + (f"  [{result['error'][:110]}]" if result["error"] else ""))
        if result["status"] == "timeout":
            stopped = f"N={n} exceeded the {cap:g} s cap"
        elif result["status"] in ("failed", "crashed"):
            stopped = f"N={n} failed: {(result['error'] or '')[:160]}"
    return rows


def check_against(reference: list | None, values: list | None) -> float | None:
    """Largest difference of two frequency responses relative to the reference's largest value
    (a point far above the chain's resonances is ~1e-15 and pure round-off: no relative figure)."""
    if not reference or not values:
        return None
    a = [complex(re, im) for re, im in reference]
    b = [complex(re, im) for re, im in values]
    return max(abs(x - y) for x, y in zip(a, b)) / max(max(abs(x) for x in a), 1e-300)


# ---------------------------------------------------------------------- formatting
def fmt_s(value: float | None) -> str:
    if value is None:
        return "—"
    if value >= 100:
        return f"{value:.0f}"
    if value >= 1:
        return f"{value:.2f}"
    if value >= 0.01:
        return f"{value:.3f}"
    return f"{value * 1000:.2f}ms"


def table(header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(str(x)) for x in column) for column in zip(header, *rows)]
    line = lambda cells: "  ".join(str(c).rjust(w) for c, w in zip(cells, widths))  # noqa: E731
    return "\n".join([line(header), line(["-" * w for w in widths])] + [line(r) for r in rows])


def total_of(result: dict | None, stages: list[str]) -> float | None:
    if not result or result.get("status") != "ok":
        return None
    try:
        return sum(result["stages"][s]["seconds"] for s in stages)
    except KeyError:
        return None


def cell(result: dict | None, stages: list[str], cap: float) -> str:
    if result is None:
        return "n/a"
    status = result.get("status")
    if status == "ok":
        return fmt_s(total_of(result, stages))
    if status == "timeout":
        return f"> {cap:g}"
    if status == "not run":
        return "·"
    if status == "failed":
        return "unsupported" if "Loop" in (result.get("error") or "") else "failed"
    return status or "?"


def peak(result: dict | None) -> str:
    info = (result or {}).get("info") or {}
    if "peak_mb" not in info:
        return "—"
    added = info["peak_mb"] - info.get("baseline_mb", info["peak_mb"])
    return f"{info['peak_mb']:.0f} (+{added:.0f})"


def per_machine(bonds: float, seconds: float, result: dict) -> float | None:
    """``seconds`` in units of the driver's memory pass per bond (see ``memory_pass_seconds``)."""
    touch = result.get("info", {}).get("memory_pass_s")
    return seconds / (touch / bonds) if touch else None


def slope(points: list[tuple[float, float]]) -> float | None:
    """Least-squares slope of log(time) against log(bonds)."""
    points = [(x, y) for x, y in points if x and y and x > 0 and y > 0]
    if len(points) < 2:
        return None
    lx = [math.log(x) for x, _ in points]
    ly = [math.log(y) for _, y in points]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx else None


# ---------------------------------------------------------------------- plot
def plot(results: dict, path: Path, cap: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(14, 6))
    colours = {"plain": "tab:blue", "rigid": "tab:orange", "loop": "tab:green"}
    chains = results["chains"]
    for variant in VARIANTS:
        data = chains[variant]
        bonds = {r["n"]: r["info"].get("bonds") for r in data["ours_numeric"] if r.get("info", {}).get("bonds")}
        for key, style, label in (("ours_numeric", "-o", "ours → numeric"), ("ours_symbolic", ":s", "ours → symbolic"),
                                  ("numpy", "--^", "hand numpy"), ("bgt", "-.x", "BondGraphTools"), ("pypi", "-.d", "bondgraph (PyPI)")):
            stages = {"ours_numeric": OURS_NUMERIC, "ours_symbolic": OURS_SYMBOLIC, "numpy": NUMPY_STAGES}.get(
                key, COMPETITORS.get(key, (None,) * 6)[5])
            points = [(bonds.get(r["n"]), total_of(r, stages)) for r in data.get(key, [])]
            points = [(x, y) for x, y in points if x and y]
            if points:
                left.loglog(*zip(*points), style, color=colours[variant], label=f"{label} ({variant})", alpha=0.9,
                            markersize=4, linewidth=1.2)
            capped = [bonds.get(r["n"]) for r in data.get(key, []) if r.get("status") == "timeout" and bonds.get(r["n"])]
            if capped:
                left.loglog(capped, [cap] * len(capped), "v", color=colours[variant], markersize=9)
    left.axhline(cap, color="grey", linewidth=0.6, linestyle=":")
    left.text(30, cap * 1.1, f"time cap {cap:g} s (▼ = killed)", fontsize=8, color="grey")
    left.set_xlabel("bonds")
    left.set_ylabel("seconds, from nothing to matrices")
    left.set_title("Mass chains: time to numeric (symbolic) matrices")
    left.grid(True, which="both", alpha=0.3)
    left.legend(fontsize=7, ncol=2)

    plain = chains["plain"]["ours_numeric"]
    bonds = [r["info"].get("bonds") for r in plain if r.get("status") == "ok"]
    for stage, style in zip(OURS_NUMERIC, ("-o", "-s", "-^", "-D", "-v")):
        points = [(r["info"]["bonds"], r["stages"][stage]["seconds"]) for r in plain if r.get("status") == "ok" and stage in r["stages"]]
        if points:
            right.loglog(*zip(*points), style, label=f"{stage} (plain)", markersize=4)
    for variant in VARIANTS:
        points = [(r["info"]["bonds"], r["stages"]["causality"]["seconds"]) for r in results["causality"].get(variant, [])
                  if r.get("status") == "ok"]
        if points:
            right.loglog(*zip(*points), ":x", color=colours[variant], label=f"SCAP alone ({variant})", markersize=6)
    if bonds:
        x0 = min(bonds)
        xs = [x0, 2e5]
        ref = next(r["stages"]["causality"]["seconds"] for r in plain if r.get("status") == "ok")
        right.loglog(xs, [ref * x / x0 for x in xs], color="black", linewidth=0.8, linestyle="--", label="linear in bonds")
        right.loglog(xs, [ref * (x / x0) ** 2 for x in xs], color="grey", linewidth=0.8, linestyle="--", label="quadratic")
        passes = [(r["info"]["bonds"], r["info"]["memory_pass_s"]) for r in plain
                  if r.get("status") == "ok" and r["info"].get("memory_pass_s")]
        if passes:  # the machine's cost per bond: linear work slows as the working set leaves the caches
            b0, p0 = passes[0]
            right.loglog([b for b, _ in passes], [ref * p / p0 for _, p in passes], color="black", linewidth=1.2,
                         linestyle="-.", label="one memory pass over the bonds (machine baseline)")
    right.axvline(1e5, color="grey", linewidth=0.5)
    right.axhline(1.0, color="grey", linewidth=0.5)
    right.set_ylim(1e-5, 1e3)
    right.set_xlabel("bonds")
    right.set_ylabel("seconds")
    right.set_title("Ours, stage by stage (plain chain) and SCAP alone")
    right.grid(True, which="both", alpha=0.3)
    right.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------- sections
def check_chain_spec() -> None:
    """The competitors' chain description must be ``mass_chain`` element for element, bond for bond."""
    sys.path.insert(0, str(DRIVERS))
    from _harness import chain_spec
    from chains import mass_chain

    for variant in VARIANTS:
        graph = mass_chain(7, variant)
        elements, bonds = chain_spec(7, variant)
        ours_elements = [(name, e.kind) for name, e in graph.elements.items()]
        ours_bonds = [(b.tail, b.head) for b in graph.bonds]
        if sorted(ours_elements) != sorted((name, kind) for name, kind, _ in elements) or sorted(ours_bonds) != sorted(bonds):
            raise SystemExit(f"benchmarks/competitors/_harness.py chain_spec differs from benchmarks/chains.py mass_chain ({variant})")


def run_chains(args, pythons: dict) -> dict:
    check_chain_spec()
    sizes = QUICK_SIZES if args.quick else SIZES
    if args.sizes:
        sizes = args.sizes
    out = {}
    for variant in VARIANTS:
        say(f"\n[chains: {variant}]")
        data = {
            "ours_numeric": series("ours → numeric", sys.executable, "ours_chain.py", variant, sizes, args.cap, args.memory_gb,
                                   mode="numeric", fast=True),
            "ours_symbolic": series("ours → symbolic", sys.executable, "ours_chain.py", variant, sizes, args.cap, args.memory_gb,
                                    mode="symbolic", fast=True),
            "numpy": series("hand numpy", sys.executable, "hand_numpy.py", variant, sizes, args.cap, args.memory_gb, fast=True),
        }
        for key, (label, _, _, _, script, _) in COMPETITORS.items():
            if pythons.get(key):
                data[key] = series(label, pythons[key], script, variant, sizes, args.cap, args.memory_gb)
        reference = {r["n"]: r["info"].get("frf") for r in data["numpy"]}
        for key, rows in data.items():
            for r in rows:
                if r.get("info", {}).get("frf") and key != "numpy":
                    r["check_rel_diff"] = check_against(reference.get(r["n"]), r["info"]["frf"])
        out[variant] = data
    return out


def run_causality(args) -> dict:
    from chains import mass_chain

    targets = [1e3, 1e4] if args.quick else [1e3, 1e4, 1e5]
    out = {}
    say("\n[causality alone]")
    for variant in VARIANTS:
        per_mass = (len(mass_chain(20, variant).bonds) - len(mass_chain(10, variant).bonds)) / 10
        sizes = [max(2, round(t / per_mass)) for t in targets]
        rows = []
        for n in sizes:
            result = run_driver(sys.executable, "ours_chain.py", ["--variant", variant, "--n", str(n), "--repeat", "5", "--mode", "causality"],
                                args.cap, args.memory_gb)
            result["n"] = n
            rows.append(result)
            t = result["stages"].get("causality", {}).get("seconds")
            say(f"  SCAP {variant:<6} N={n:<6} bonds={result['info'].get('bonds', '?'):<7} {fmt_s(t) if t else result['status']}")
            if result["status"] != "ok":
                break
        out[variant] = rows
    return out


def run_coach(args) -> dict:
    out = {}
    say("\n[coach]")
    for mode in ("numeric", "symbolic", "codegen", "ride", "frf"):
        result = run_driver(sys.executable, "ours_coach.py", ["--mode", mode], max(args.cap, 120.0), args.memory_gb)
        out[mode] = result
        shown = ", ".join(f"{k}: {fmt_s(v['seconds'])}" for k, v in result["stages"].items())
        say(f"  {mode:<9} {result['status']:<8} {shown}" + (f"  [{result['error'][:200]}]" if result["error"] else ""))
        if result["info"].get("skipped"):
            say(f"            skipped: {result['info']['skipped']}")
    return out


# ---------------------------------------------------------------------- report
def print_chain_tables(results: dict, cap: float) -> None:
    chains = results["chains"]
    labels = {"bgt": "BondGraphTools", "pypi": "bondgraph(PyPI)"}
    for variant in VARIANTS:
        data = chains[variant]
        by_n = {key: {r["n"]: r for r in rows} for key, rows in data.items()}
        sizes = [r["n"] for r in data["ours_numeric"]]
        say(f"\nChain '{variant}': seconds from nothing (build included) to numeric matrices; '> {cap:g}' = killed at the cap, "
            "'·' = not run after that; check = max difference of a_first/F from hand numpy over 4 frequencies, relative to its largest value (N ≤ 200)")
        header = ["N", "bonds", "ours", "ours symb.", *[labels[k] for k in COMPETITORS if k in data], "hand numpy", "ours/numpy", "check"]
        rows = []
        for n in sizes:
            ours = by_n["ours_numeric"].get(n)
            bonds = (ours or {}).get("info", {}).get("bonds", "")
            t_ours, t_np = total_of(ours, OURS_NUMERIC), total_of(by_n["numpy"].get(n), NUMPY_STAGES)
            checks = []
            for key in ["ours_numeric", *[k for k in COMPETITORS if k in data]]:
                d = (by_n[key].get(n) or {}).get("check_rel_diff")
                if d is not None:
                    checks.append(f"{'ours' if key == 'ours_numeric' else key}:{'ok' if d < 1e-8 else 'WRONG'}({d:.0e})")
            rows.append([n, bonds, cell(ours, OURS_NUMERIC, cap), cell(by_n["ours_symbolic"].get(n), OURS_SYMBOLIC, cap),
                         *[cell(by_n[k].get(n), COMPETITORS[k][5], cap) for k in COMPETITORS if k in data],
                         cell(by_n["numpy"].get(n), NUMPY_STAGES, cap),
                         f"{t_ours / t_np:.0f}×" if t_ours and t_np else "—", " ".join(checks)])
        say(table(header, rows))
        say(f"\n  ours, stage by stage ({variant}); peak MB = peak RSS of the measurement process (+ added by the measured work)")
        header = ["N", "bonds", "states", *OURS_NUMERIC, "symbolic", "peak MB num.", "peak MB symb."]
        rows = []
        for n in sizes:
            r, s = by_n["ours_numeric"].get(n) or {}, by_n["ours_symbolic"].get(n) or {}
            stage = lambda res, name: fmt_s(res.get("stages", {}).get(name, {}).get("seconds"))  # noqa: E731
            rows.append([n, r.get("info", {}).get("bonds", ""), r.get("info", {}).get("states", ""),
                         *[stage(r, x) for x in OURS_NUMERIC],
                         stage(s, "symbolic") if s.get("status") == "ok" else cell(s, OURS_SYMBOLIC, cap), peak(r), peak(s)])
        say(table(header, rows))
        for key in [k for k in COMPETITORS if k in data] + ["numpy"]:
            stages = COMPETITORS[key][5] if key in COMPETITORS else NUMPY_STAGES
            rows = []
            for r in data[key]:
                if r.get("status") == "not run":
                    continue
                rows.append([r["n"], *[fmt_s(r["stages"].get(x, {}).get("seconds")) for x in stages],
                             r.get("status"), peak(r), (r.get("error") or "")[:70]])
            name = labels.get(key, "hand numpy")
            say(f"\n  {name}, stage by stage ({variant})")
            say(table(["N", *stages, "status", "peak MB", "note"], rows))


def evaluate_targets(results: dict) -> list[dict]:
    targets = []
    chains, causality, coach = results["chains"], results["causality"], results["coach"]

    def add(name, figure, met, note=""):
        targets.append({"target": name, "figure": figure, "met": met, "note": note})

    # causality
    for variant in VARIANTS:
        rows = [r for r in causality.get(variant, []) if r.get("status") == "ok"]
        pts = [(r["info"]["bonds"], r["stages"]["causality"]["seconds"]) for r in rows]
        big = [p for p in pts if p[0] >= 0.9e5]
        k = slope(pts)
        relative = slope([(b, per_machine(b, t, r)) for (b, t), r in zip(pts, rows)])
        if big:
            add(f"SCAP: 10⁵ bonds < 1 s ({variant})", f"{big[-1][1]:.3f} s at {big[-1][0]} bonds", big[-1][1] < 1.0)
        elif rows:
            add(f"SCAP: 10⁵ bonds < 1 s ({variant})", "not measured at 10⁵ bonds (--quick)", None)
        if k is not None:
            judged = relative if relative is not None else k
            add(f"SCAP: linear in bonds ({variant})",
                f"log-log slope {k:.2f} in seconds, {relative if relative is not None else float('nan'):.2f} in memory passes, "
                f"over {pts[0][0]}…{pts[-1][0]} bonds", judged < 1.15,
                "judged in memory passes: the machine's own cost per bond grows with size (cache)")
    # equations
    plain = {r["n"]: r for r in chains["plain"]["ours_numeric"]}
    r40 = plain.get(40)
    t40 = total_of(r40, OURS_NUMERIC)
    if t40 is not None:
        t40g = total_of(r40, OURS_NUMERIC[1:])
        add("40-mass chain to numeric matrices < 20 ms", f"{t40 * 1000:.1f} ms from nothing; {t40g * 1000:.1f} ms from the built graph",
            t40 < 0.020, "median of 11, explicit state space included")
    for variant in VARIANTS:
        r = {x["n"]: x for x in chains[variant]["ours_numeric"]}.get(10000)
        if r is None:
            continue
        t = total_of(r, OURS_NUMERIC)
        figure = f"{t:.2f} s" if t is not None else f"{r['status']}" + (f" ({r['error'][:80]})" if r.get("error") else "")
        if r["status"] == "timeout":
            done = ", ".join(f"{k} {fmt_s(v['seconds'])}" for k, v in r["stages"].items())
            figure = f"> cap; finished stages: {done}"
        add(f"10 000-mass chain to numeric matrices < 5 s ({variant})", figure + f"; peak {peak(r)} MB", t is not None and t < 5.0)
    for variant in VARIANTS:
        rows = [r for r in chains[variant]["ours_numeric"] if r.get("status") == "ok" and r["n"] >= 100]
        pts = [(r["info"]["bonds"], total_of(r, OURS_NUMERIC)) for r in rows]
        k = slope(pts)
        machine = [(b, per_machine(b, t, r)) for (b, t), r in zip(pts, rows)]
        relative = slope(machine) if all(y for _, y in machine) else None
        if k is not None:
            judged = machine if relative is not None else pts
            local = [math.log(b[1] / a[1]) / math.log(b[0] / a[0]) for a, b in zip(judged, judged[1:])]
            k_judged = relative if relative is not None else k
            add(f"equations: cost no faster than linear in bonds ({variant})",
                f"slope {k:.2f} in seconds, {k_judged:.2f} in memory passes (N={rows[0]['n']}…{rows[-1]['n']}); "
                f"steepest step {max(local):.2f}", k_judged < 1.15 and max(local) < 1.3,
                "judged in memory passes: the machine's own cost per bond grows with size (cache)")
    # coach
    num = coach.get("numeric", {})
    if num.get("status") == "ok":
        cold = num["stages"]["coach_model() cold"]["seconds"]
        imp = num["stages"]["import"]["seconds"]
        add("coach to numeric state space < 1 s", f"{cold:.3f} s cold after imports ({cold + imp:.3f} s with imports, "
            f"{num['stages']['coach_model() again, graph rebuilt']['seconds']:.3f} s rebuilt warm)", cold < 1.0)
    sym = coach.get("symbolic", {})
    if sym.get("status") == "ok":
        t = sym["info"]["from_nothing_s"]
        add("coach to fully symbolic matrices < 30 s", f"{t:.2f} s from nothing (imports included); "
            f"{sym['info']['parameter_symbols']} parameter symbols in {sym['info']['nonzero_entries']} nonzero entries", t < 30.0)
    frf = coach.get("frf", {})
    if frf.get("status") == "ok":
        st, info = frf["stages"], frf["info"]
        pipeline = st["FRF + PSD + weighting (ride_analysis, model built)"]["seconds"]
        control_t = st["python-control frequency_response"]["seconds"]
        modal = st["ours frequency_response('modal')"]["seconds"]
        solve = st["ours frequency_response('solve')"]["seconds"]
        add("coach FRF + PSD + weighting, 2 000 f, < 0.2 s", f"{pipeline:.3f} s", pipeline < 0.2)
        best = min(modal, solve)
        add("coach FRF ≥ 20× faster than python-control", f"{control_t / modal:.2f}× (modal, the default), {control_t / solve:.2f}× (solve); "
            f"control {control_t:.3f} s, ours {modal:.3f} / {solve:.3f} s", control_t / best >= 20)
        diff = max(info["max_rel_diff_modal"], info["max_rel_diff_solve"])
        add("coach FRF equals python-control to 1e-9", f"max rel. diff {diff:.1e} (per channel); eigenvector cond {info['eigenvector_condition']:.1e}",
            diff <= 1e-9)
    return targets


def print_coach(results: dict) -> None:
    coach = results["coach"]
    say("\nICF coach (each row a fresh process; seconds)")
    rows = []
    for mode, result in coach.items():
        if mode == "frf":
            continue
        for name, record in result["stages"].items():
            rows.append([mode, name, fmt_s(record["seconds"])])
        info = result["info"]
        extra = {k: v for k, v in info.items() if k not in ("done", "peak_mb")}
        rows.append([mode, "from nothing (process wall, interpreter start included)", fmt_s(result["wall_s"])])
        rows.append([mode, f"peak MB {info.get('peak_mb', 0):.0f}; " + ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                                                                         for k, v in extra.items()), ""])
    say(table(["what", "stage", "s"], rows))
    frf = coach.get("frf")
    if frf:
        say("\nCoach frequency response: 2 000 frequencies (0.1–100 Hz), 16 inputs × 5 outputs, 74 states")
        rows = [[name, fmt_s(r["seconds"]), fmt_s(r.get("min"))] for name, r in frf["stages"].items()]
        say(table(["what", "median s", "min s"], rows))
        info = frf["info"]
        say("  " + ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in info.items() if k not in ("done",)))


def profile_recipe(target: str) -> list[str] | None:
    """``profile_target.py`` arguments that reproduce a missed target, or None."""
    variant = next((v for v in VARIANTS if f"({v})" in target), "plain")
    if target.startswith("10 000-mass"):
        return ["chain", "--variant", variant, "--n", "10000"]
    if target.startswith("equations: cost"):
        return ["chain", "--variant", variant, "--n", "1000"]
    if target.startswith("40-mass"):
        return ["chain", "--variant", "plain", "--n", "40"]
    if "PSD" in target:
        return ["ride-pipeline"]
    if "python-control" in target and "faster" in target:
        return ["frf"]
    return None


def profile_missed(targets: list[dict], args) -> None:
    """cProfile of each missed target that has a reproducer (``--profile``)."""
    done = set()
    for t in targets:
        recipe = profile_recipe(t["target"]) if t["met"] is False else None
        if not recipe or tuple(recipe) in done:
            continue
        done.add(tuple(recipe))
        say(f"\nprofile of the missed target '{t['target']}': profile_target.py {' '.join(recipe)}")
        try:
            run = subprocess.run([sys.executable, str(DRIVERS / "profile_target.py"), *recipe, "--top", "14"], capture_output=True,
                                 text=True, timeout=max(10 * args.cap, 600), env=_clean_env())
            say(run.stdout.rstrip() or run.stderr[-800:])
        except subprocess.TimeoutExpired:
            say("  (profile did not finish in time)")


def source_state() -> dict:
    """The commit measured, and whether the library's files differ from it (others share the tree)."""
    def git(*arguments):
        try:
            return subprocess.run(["git", *arguments], cwd=ROOT, capture_output=True, text=True, timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    return {"commit": git("rev-parse", "HEAD"),
            "uncommitted_library_changes": git("status", "--porcelain", "--", "bondgraph", "models", "codegen").splitlines()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help=f"sizes {QUICK_SIZES}, causality to 10⁴ bonds, cap 10 s unless --cap")
    parser.add_argument("--cap", type=float, default=None, help="per-size time cap in seconds (default 60, quick 10)")
    parser.add_argument("--json", type=Path, default=BENCH / "results" / "results.json", help="JSON output")
    parser.add_argument("--plot", type=Path, default=None, help="scaling plot PNG (default: beside the JSON, scaling.png)")
    parser.add_argument("--sizes", type=int, nargs="*", help="chain sizes (masses) instead of the default list")
    parser.add_argument("--memory-gb", type=float, default=16.0, help="address-space limit of each measurement (default 16)")
    parser.add_argument("--no-competitors", action="store_true", help="skip BondGraphTools and bondgraph (PyPI)")
    parser.add_argument("--blas-threads", type=int, default=None,
                        help="BLAS threads in each measurement (default: the library's own; 1 steadies dense "
                             "LAPACK timings when other work shares the 2 cores)")
    parser.add_argument("--profile", action="store_true", help="cProfile every missed target that has a reproducer")
    parser.add_argument("--only", choices=("chains", "causality", "coach"), nargs="*", help="run only these sections")
    args = parser.parse_args()
    if args.cap is None:
        args.cap = 10.0 if args.quick else 60.0
    global BLAS_THREADS
    BLAS_THREADS = args.blas_threads
    plot_path = args.plot or args.json.with_name("scaling.png")
    sections = set(args.only or ("chains", "causality", "coach"))

    say(f"benchmarks: {platform.python_implementation()} {platform.python_version()}, {os.cpu_count()} cores, "
        f"cap {args.cap:g} s per size, memory limit {args.memory_gb:g} GB per measurement, "
        f"BLAS threads {args.blas_threads or 'default'}, load average {os.getloadavg()[0]:.2f}")
    state = source_state()
    say(f"source: commit {state['commit'][:10] or '?'}" + (f", uncommitted changes in {len(state['uncommitted_library_changes'])} "
        "library files (measured as they are)" if state["uncommitted_library_changes"] else ", library files as committed"))
    started = time.perf_counter()
    pythons, venv_notes = {}, {}
    if "chains" in sections and not args.no_competitors:
        say("\n[competitors' venvs]")
        for key in COMPETITORS:
            python, note = ensure_venv(key)
            pythons[key], venv_notes[key] = python, note
            say(f"  {COMPETITORS[key][0]}: {note}" + ("" if python else "  — left out of this run"))
    results = {"machine": {"python": platform.python_version(), "cores": os.cpu_count(), "platform": platform.platform(),
                           "load_average_at_start": os.getloadavg(), "blas_threads": args.blas_threads},
               "source": source_state(),
               "cap_s": args.cap, "quick": args.quick, "venvs": venv_notes,
               "chains": {v: {"ours_numeric": []} for v in VARIANTS}, "causality": {}, "coach": {}}
    if "chains" in sections:
        results["chains"] = run_chains(args, pythons)
    if "causality" in sections:
        results["causality"] = run_causality(args)
    if "coach" in sections:
        results["coach"] = run_coach(args)

    say("\n" + "=" * 100)
    if "chains" in sections:
        print_chain_tables(results, args.cap)
    if "causality" in sections:
        say("\nCausality (SCAP) alone, median of 5")
        rows = []
        for variant, rs in results["causality"].items():
            for r in rs:
                t = r["stages"].get("causality", {}).get("seconds")
                b = r["info"].get("bonds")
                rows.append([variant, r["n"], b or "", fmt_s(t) if t else r["status"], f"{1e6 * t / b:.2f}" if t and b else "—", peak(r)])
        say(table(["variant", "N", "bonds", "SCAP s", "µs/bond", "peak MB"], rows))
    if "coach" in sections:
        print_coach(results)
    if "chains" in sections and "causality" in sections and "coach" in sections:
        targets = evaluate_targets(results)
        results["targets"] = targets
        say("\nTargets")
        say(table(["target", "met", "figure"],
                  [[t["target"], {True: "MET", False: "MISSED", None: "—"}[t["met"]], t["figure"]] for t in targets]))
    if args.profile and results.get("targets"):
        profile_missed(results["targets"], args)
    for key, note in venv_notes.items():
        if not pythons.get(key):
            say(f"\nNOTE: {COMPETITORS[key][0]} could not be installed: {note}")
    results["elapsed_s"] = time.perf_counter() - started
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=1, default=str))
    if "chains" in sections:
        try:
            plot(results, plot_path, args.cap)
            say(f"\nplot: {plot_path}")
        except Exception as exc:  # the tables and the JSON matter more than the picture
            say(f"\nplot failed: {type(exc).__name__}: {exc}")
    say(f"json: {args.json}\nelapsed {results['elapsed_s']:.0f} s")


if __name__ == "__main__":
    main()
