#!/usr/bin/env python3
"""Alternating solves of apex (trapezoidal and default scheme) and of lap.py
(CasADi + IPOPT) on one track; prints the comparison table (run.sh calls it).

apex's times are those of the whole `apex solve` process (wall, and CPU
summed over its threads); lap.py's are its own (NLP construction and the
homotopy, without starting Python and importing CasADi).
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, log):
    """Runs `cmd` with its output into `log`; (wall, CPU) seconds."""
    wall, cpu = time.perf_counter(), children_cpu()
    with open(log, "w") as f:
        code = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    wall, cpu = time.perf_counter() - wall, children_cpu() - cpu
    if code != 0:
        sys.exit(f"{' '.join(cmd)} exited with {code}: see {log}")
    return wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--apex", required=True)
    ap.add_argument("--track", required=True)
    ap.add_argument("--profile", required=True, help="apex track export of the track")
    ap.add_argument("--ds", default="5")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    solvers = {
        "apex trapezoidal": ["--scheme", "trapezoidal"],
        "apex default": [],
    }
    res = {name: [] for name in [*solvers, "casadi map", "casadi sx"]}
    for i in range(1, a.runs + 1):
        print(f"run {i} of {a.runs}", file=sys.stderr, flush=True)
        for name, extra in solvers.items():
            out = os.path.join(a.work, f"{name.replace(' ', '-')}-{i}")
            cmd = [a.apex, "solve", "--track", a.track, "--ds", a.ds, "--battery", "on",
                   *extra, "--json", out + ".json"]
            wall, cpu = run(cmd, out + ".log")
            with open(out + ".json") as f:
                r = json.load(f)
            if r["status"] != "converged":
                sys.exit(f"{name}: {r['status']}")
            r.update(wall_s=wall, cpu_s=cpu)
            res[name].append(r)
        for build in ("map", "sx"):
            out = os.path.join(a.work, f"casadi-{build}-{i}")
            cmd = [sys.executable, os.path.join(HERE, "lap.py"), "--profile", a.profile,
                   "--ds", a.ds, "--battery", "on", "--build", build, "--json", out + ".json"]
            run(cmd, out + ".log")
            with open(out + ".json") as f:
                res[f"casadi {build}"].append(json.load(f))

    def med(name, key):
        return statistics.median(r[key] for r in res[name])

    cas = res["casadi map"][0]
    ref = cas["lap_time_s"]
    print(f"{a.track}, ds = {a.ds} m, battery on, {cas['nodes']} nodes; "
          f"times: medians of {a.runs} alternating runs")
    print()
    print("| solver | scheme | lap time [s] | vs IPOPT | J [s] | iterations |")
    print("|---|---|---:|---:|---:|---:|")
    print(f"| CasADi {cas['casadi']} + IPOPT | trapezoidal | {ref:.7f} | - | "
          f"{cas['objective']:.7f} | {cas['iterations']} |")
    for name, scheme in (("apex trapezoidal", "trapezoidal"),
                         ("apex default", "hermite-simpson-penalised")):
        r = res[name][0]
        lap = r["lap_time_s"]
        print(f"| apex | {scheme} | {lap:.7f} | {100 * (lap - ref) / ref:+.1e} % | "
              f"{r['objective']:.7f} | {r['iterations']} |")
    print()
    ipopt = {
        "CasADi + IPOPT, --build map (construction and solves)": (
            med("casadi map", "wall_s"), med("casadi map", "cpu_s")),
        "CasADi + IPOPT, --build sx (construction and solves)": (
            med("casadi sx", "wall_s"), med("casadi sx", "cpu_s")),
        "CasADi + IPOPT, --build sx, the solver calls alone": (
            med("casadi sx", "ipopt_s"), None),
    }
    apex = {
        "apex trapezoidal": (med("apex trapezoidal", "wall_s"), med("apex trapezoidal", "cpu_s")),
        "apex hermite-simpson-penalised": (
            med("apex default", "wall_s"), med("apex default", "cpu_s")),
    }
    print("| run | wall [s] | CPU [s] | / apex trapezoidal, wall | / apex default, wall |")
    print("|---|---:|---:|---:|---:|")
    (ta, _), (td, _) = apex.values()
    for name, (w, c) in {**ipopt, **apex}.items():
        cpu = "-" if c is None else f"{c:.3f}"
        print(f"| {name} | {w:.3f} | {cpu} | {w / ta:.1f} | {w / td:.1f} |")
    print()
    for build in ("map", "sx"):
        print(f"IPOPT stages ({build}):", ", ".join(
            f"{s['name']} {s['iterations']} it. {s['time_s']:.2f} s (solver call "
            f"{s['ipopt_s']:.2f} s, of it CasADi's callbacks {s['callbacks_s']:.2f} s)"
            for s in res[f"casadi {build}"][0]["stages"]))
    print("each run, wall [s] (map, sx, sx solver calls, apex trapezoidal, apex default):",
          "; ".join(f"{m['wall_s']:.2f}, {x['wall_s']:.2f}, {x['ipopt_s']:.2f}, "
                    f"{t['wall_s']:.2f}, {d['wall_s']:.2f}"
                    for m, x, t, d in zip(res["casadi map"], res["casadi sx"],
                                          res["apex trapezoidal"], res["apex default"])))
    with open(os.path.join(a.work, "summary.json"), "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
