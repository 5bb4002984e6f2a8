#!/usr/bin/python3
"""Plots of `hooke study` (issue 3), drawn with Debian's matplotlib from the CSV files in DIR.

usage: /usr/bin/python3 tools/plot_study.py DIR

Writes PNG and SVG next to the CSVs:
  work_precision  error at T vs force evaluations and vs wall time (log-log), one line per
                  integrator, the last stable point marked (unstable runs as x on the axis floor)
  convergence     error vs dt with the fitted order in the legend (fixed-step methods)
  rigidity        error against the rigid reference vs cost while k sweeps 1e4 .. 1e7 (rigidity.csv)
  spin_loss       |L| / |L0| over time per integrator (spin.csv, spinning bodies only)
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def save(fig, out, name):
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=110)
    plt.close(fig)


def fit_order(dts, errs):
    """Least-squares slope of log(err) vs log(dt) over the stable, above-round-off points."""
    pts = [(math.log(d), math.log(e)) for d, e in zip(dts, errs) if e > 1e-13 and d > 0]
    if len(pts) < 2:
        return math.nan
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx > 0 else math.nan


def by_integrator(rows):
    groups = {}
    for r in rows:
        groups.setdefault(r["integrator"], []).append(r)
    return groups


def work_precision(rows, out):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for name, rs in by_integrator(rows).items():
        stable = [r for r in rs if r["stable"] == "1" and num(r["max_error"]) > 0]
        for ax, key in zip(axes, ("force_evals", "wall_s")):
            xs = [num(r[key]) for r in stable]
            ys = [num(r["max_error"]) for r in stable]
            order = sorted(range(len(xs)), key=lambda i: xs[i])
            line, = ax.loglog([xs[i] for i in order], [ys[i] for i in order], "o-", label=name, ms=4)
            if order:
                # The last stable point: the cheapest run that stayed stable.
                ax.loglog([xs[order[0]]], [ys[order[0]]], "s", ms=10, mfc="none", color=line.get_color())
    for ax, label in zip(axes, ("force evaluations", "wall time of one run [s] (median)")):
        ax.set_xlabel(label)
        ax.set_ylabel("max particle position error at T [m]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title("work-precision (square: cheapest stable run)")
    axes[1].set_title("error vs wall time")
    save(fig, out, "work_precision")


def convergence(rows, out):
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for name, rs in by_integrator(rows).items():
        fixed = [r for r in rs if num(r["dt"]) > 0 and r["stable"] == "1" and num(r["max_error"]) > 0]
        if not fixed:
            continue
        fixed.sort(key=lambda r: num(r["dt"]))
        dts = [num(r["dt"]) for r in fixed]
        errs = [num(r["max_error"]) for r in fixed]
        p = fit_order(dts, errs)
        ax.loglog(dts, errs, "o-", ms=4, label=f"{name} (order {p:.2f})")
    ax.set_xlabel("dt [s]")
    ax.set_ylabel("max particle position error at T [m]")
    ax.set_title("convergence (fitted order)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, out, "convergence")


def rigidity(rows, out):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for name, rs in by_integrator(rows).items():
        ok = [r for r in rs if r["stable"] == "1"]
        ok.sort(key=lambda r: num(r["k"]))
        axes[0].loglog([num(r["force_evals"]) for r in ok], [num(r["rigid_error"]) for r in ok], "o-", ms=4, label=name)
        axes[1].loglog([num(r["k"]) for r in ok], [num(r["rigid_error"]) for r in ok], "o-", ms=4, label=name)
    axes[0].set_xlabel("force evaluations (dt = 0.5 of the stable dt)")
    axes[1].set_xlabel("spring stiffness k [N/m]")
    for ax in axes:
        ax.set_ylabel("max position error vs rigid body at T [m]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title("rigidity: error vs cost, k = 1e4 .. 1e7")
    axes[1].set_title("model error ~ 1/k")
    axes[0].legend(fontsize=8)
    save(fig, out, "rigidity")


def spin_loss(rows, out):
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    series = {}
    for r in rows:
        step = r["dt"] if num(r["dt"]) > 0 else "tol " + r["tol"]
        series.setdefault((r["integrator"], step), []).append((num(r["t"]), num(r["L_over_L0"])))
    for (name, step), pts in sorted(series.items()):
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] for p in pts], label=f"{name} {step}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|L| / |L0|")
    ax.set_title("spin loss")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=6, ncol=2)
    save(fig, out, "spin_loss")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_study.py DIR")
    out = sys.argv[1]
    study = os.path.join(out, "study.csv")
    if not os.path.exists(study):
        sys.exit(f"plot_study.py: {study} not found")
    rows = read(study)
    work_precision(rows, out)
    convergence(rows, out)
    if os.path.exists(os.path.join(out, "rigidity.csv")):
        rigidity(read(os.path.join(out, "rigidity.csv")), out)
    if os.path.exists(os.path.join(out, "spin.csv")):
        spin_loss(read(os.path.join(out, "spin.csv")), out)


if __name__ == "__main__":
    main()
