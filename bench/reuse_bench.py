"""Reuse of subsystem formulas (anadyn.dynamics.reuse): what the cache saves.

    .venv/bin/python bench/reuse_bench.py [--repeat 3] [--json out.json]

Every figure is the best CPU time (``time.process_time``, the least disturbed by other load on
the machine) of ``repeat`` sealed derivations (more for quick robots: about 2 s of runs) — all
three written-out forms and the programs — in this process, each in a copy of the same cache
state, reading the cache and writing the new results included:

* **fresh**: ``derive(model)``, no cache;
* **cold**: ``derive_with_reuse`` into an empty cache (the cost of recording);
* **after ...**: ``derive_with_reuse`` with the cache holding only the robots derived before it (the
  paper's Example 2 after Example 1; an arm after arms that share its wrist);
* **again**: a later run of the same robot (its own results cached).

Every cached derivation is checked to print exactly what the fresh one prints.
"""
from __future__ import annotations

import argparse
import gc
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

import symengine as se

from anadyn import derive, load
from anadyn.codegen import text
from anadyn.derivation import derive_with_reuse
from anadyn.model.joints import JOINT_TYPES
from anadyn.model.model import Body, Joint, Model

def reps(model, repeat):
    """``repeat``, or more for a quick robot (about 2 s of runs, at most 15)."""
    t = time.process_time()
    derive(model)
    return max(repeat, min(15, int(2.0 / max(time.process_time() - t, 1e-3))))


def time_fresh(model, repeat):
    ts = []
    for _ in range(repeat):
        gc.collect()
        t = time.process_time()
        dyn = derive(model)
        ts.append(time.process_time() - t)
    return min(ts), text.render(dyn)


def time_cached(model, state: Path | None, repeat, work: Path):
    """Best time of derive_with_reuse(model) starting each time from a copy of ``state``."""
    ts, rep, dyn = [], None, None
    for i in range(repeat):
        d = work / f"run{time.perf_counter_ns()}"
        if state is not None:
            shutil.copytree(state, d)
        gc.collect()
        t = time.process_time()
        dyn, rep = derive_with_reuse(model, d)
        ts.append(time.process_time() - t)
        shutil.rmtree(d, ignore_errors=True)
    return min(ts), rep, text.render(dyn)


def populate(models, work: Path) -> Path:
    d = Path(tempfile.mkdtemp(dir=work))
    for m in models:
        derive_with_reuse(m, d)
    return d


# -- a family of arms that share a wrist -----------------------------------------------------------
S = se.Symbol


def body(tag, jtype, axis, offset=(0, 0, 0), com=(0, 0, 0), full=False):
    """A body with symbolic parameters named after ``tag`` (mo<tag>, mc<tag>, I<tag>xx, …)."""
    a = tuple(se.Integer(x) for x in axis)
    if full:
        xx, yy, zz, xy, xz, yz = (S(f"I{tag}{p}") for p in ("xx", "yy", "zz", "xy", "xz", "yz"))
        inertia = ((xx, -xy, -xz), (-xy, yy, -yz), (-xz, -yz, zz))
    else:
        inertia = ((S(f"I{tag}x"), 0, 0), (0, S(f"I{tag}y"), 0), (0, 0, S(f"I{tag}z")))
    return Body(name=f"body{tag}", joint=Joint(JOINT_TYPES[jtype], a, None, f"j{tag}"),
                offset=tuple(se.sympify(x) for x in offset), mass=S(f"mo{tag}"),
                first_moment=tuple(se.sympify(x) * S(f"mc{tag}") for x in com),
                inertia=tuple(tuple(se.sympify(x) for x in row) for row in inertia))


def wrist():
    """A roll-pitch-roll wrist on a flange at distance lw; full inertia tensors."""
    return (body("w1", "revolute", (1, 0, 0), offset=(S("lw"), 0, 0), com=(1, 0, 0), full=True),
            body("w2", "revolute", (0, 0, 1), com=(1, 0, 0), full=True),
            body("w3", "revolute", (1, 0, 0), offset=(S("lt"), 0, 0), com=(1, 0, 0), full=True))


HEADS = {
    # name: bodies before the wrist
    "gantry-ppp": (body(1, "prismatic", (0, 0, 1), com=(0, 0, -1)),
                   body(2, "prismatic", (1, 0, 0), com=(-1, 0, 0)),
                   body(3, "prismatic", (0, -1, 0), com=(0, 1, 0))),
    "cylindrical-rpp": (body(1, "revolute", (0, 1, 0), com=(1, 0, 0)),
                        body(2, "prismatic", (0, 1, 0), com=(0, -1, 0)),
                        body(3, "prismatic", (1, 0, 0), com=(-1, 0, 0))),
    "spherical-rrp": (body(1, "revolute", (0, 1, 0), com=(0, 1, 0)),
                      body(2, "revolute", (0, 0, 1), com=(1, 0, 0)),
                      body(3, "prismatic", (1, 0, 0), com=(-1, 0, 0))),
    "articulated-rrr": (body(1, "revolute", (0, 1, 0), com=(0, 1, 0)),
                        body(2, "revolute", (0, 0, 1), offset=(0, S("l1"), 0), com=(1, 0, 0)),
                        body(3, "revolute", (0, 0, 1), offset=(S("l2"), 0, 0), com=(1, 0, 0))),
    "scara-rr": (body(1, "revolute", (0, 1, 0), com=(1, 0, 0)),
                 body(2, "revolute", (0, 1, 0), offset=(S("l1"), 0, 0), com=(1, 0, 0))),
}


def arm(name):
    return Model(name=f"{name}+wrist", title=f"{name} arm with a roll-pitch-roll wrist",
                 bodies=HEADS[name] + wrist(), gravity=(0, -S("g"), 0), source=f"<{name}>")


# -- the runs -------------------------------------------------------------------------------
def row(label, model, fresh_t, t, rep, ok):
    k = rep.reused_from()
    return {"case": label, "robot": model.name, "N": model.N, "fresh_s": round(fresh_t, 3),
            "cached_s": round(t, 3), "saved_pct": round(100 * (1 - t / fresh_t), 1),
            "reused_bodies": f"{k}-{model.N}" if k else "-",
            "reused": rep.reused, "lookups": rep.lookups, "identical": ok}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    R = args.repeat
    work = Path(tempfile.mkdtemp(prefix="anadyn-reuse-bench-"))
    rows = []
    try:
        # the paper: Example 2 (Fig. 2) after Example 1 (Fig. 1)
        fig1, fig2 = load("telegin-fig1"), load("telegin-fig2")
        time_fresh(fig1, 1)                                      # warm up the process
        time_cached(load("telegin-fig3"), None, 1, work)
        n = reps(fig2, R)
        f_t, f_txt = time_fresh(fig2, n)
        t, rep, txt = time_cached(fig2, None, n, work)
        rows.append(row("cold (empty cache)", fig2, f_t, t, rep, txt == f_txt))
        state = populate([fig1], work)
        t, rep, txt = time_cached(fig2, state, n, work)
        rows.append(row("after telegin-fig1", fig2, f_t, t, rep, txt == f_txt))
        state = populate([fig2], work)
        t, rep, txt = time_cached(fig2, state, n, work)
        rows.append(row("again (later run)", fig2, f_t, t, rep, txt == f_txt))

        # a family of arms sharing one wrist
        names = list(HEADS)
        done = []
        for name in names:
            m = arm(name)
            n = reps(m, R)
            f_t, f_txt = time_fresh(m, n)
            if not done:
                t, rep, txt = time_cached(m, None, n, work)
                rows.append(row("cold (empty cache)", m, f_t, t, rep, txt == f_txt))
            else:
                state = populate(done, work)
                t, rep, txt = time_cached(m, state, n, work)
                rows.append(row("after " + ", ".join(x.name.split("+")[0] for x in done), m,
                                f_t, t, rep, txt == f_txt))
            state = populate([m], work)
            t, rep, txt = time_cached(m, state, n, work)
            rows.append(row("again (later run)", m, f_t, t, rep, txt == f_txt))
            done.append(m)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    print(f"{'robot':22s} {'case':44s} {'fresh [s]':>9s} {'cached [s]':>10s} {'saved':>6s} "
          f"{'reused bodies':>13s} {'results reused':>15s}")
    for r in rows:
        case = r["case"] if len(r["case"]) <= 44 else r["case"][:41] + "..."
        print(f"{r['robot']:22s} {case:44s} {r['fresh_s']:9.3f} {r['cached_s']:10.3f} "
              f"{r['saved_pct']:5.0f}% {r['reused_bodies']:>13s} "
              f"{r['reused']:7d}/{r['lookups']:<7d}" + ("" if r["identical"] else "  DIFFERS"))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1))
    return 0 if all(r["identical"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
