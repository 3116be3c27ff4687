#!/usr/bin/env python3
"""Cross-checks affctx's built-in planner against Fast Downward and VAL, when a user has them.

Writes random problems for the shipped domain (planning/affordance.pddl): n objects (tools that grasp and cut,
pound or scoop; containers; supports), props (a peg, a string, beans), some objects already in or on others (as a
state keeper leaves them), and a goal of two to four clauses, some with existential variables. Each problem is
planned by `affctx plan --domain --problem` (optimal A* and greedy); with Fast Downward on PATH (fast-downward.py
or fast-downward) also by astar(blind()) and lama-first; with VAL's Validate on PATH every plan is validated by it
too. Prints one line per problem and a summary; exits non-zero when two optimal planners disagree on a cost, when
one says unsolvable and another finds a plan, or when VAL rejects a plan.

  scripts/compare_planners.py [--affctx build/affctx] [--problems 40] [--max-objects 10] [--seed 1] [--out DIR]
"""
import argparse
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOMAIN = os.path.join(ROOT, "arm", "pddl", "affordance.pddl")

TOOLS = [("knife", ["grasp", "cut"]), ("hammer", ["grasp", "pound"]), ("spoon", ["grasp", "scoop"]),
         ("trowel", ["grasp", "scoop"]), ("scissors", ["grasp", "cut"]), ("mallet", ["grasp", "pound"])]
CONTAINERS = [("bowl", ["contain", "wrap-grasp"]), ("cup", ["contain", "wrap-grasp"]), ("pot", ["contain"])]
SUPPORTS = [("plate", ["support"]), ("turner", ["grasp", "support"])]


def make_problem(rng, n):
    objects, facts = [], []
    kinds = []
    for i in range(n):
        pool = rng.choice([TOOLS, TOOLS, CONTAINERS, SUPPORTS])
        category, affordances = rng.choice(pool)
        name = f"{category}-{i + 1}"
        objects.append(name)
        kinds.append((name, category, affordances))
        facts += [f"(has-{a} {name})" for a in affordances] + [f"(is-{category} {name})"]
    props = ["peg", "string", "beans"]
    facts += ["(is-peg peg)", "(is-string string)", "(is-beans beans)"]
    # Some objects start inside or on others (a kept state): one per container or surface.
    placed, occupied = set(), set()
    for name, _, affordances in kinds:
        if "grasp" not in affordances or rng.random() > 0.3:
            continue
        hosts = [h for h, _, a in kinds if h != name and h not in occupied and h not in placed and name not in occupied
                 and ("contain" in a or "support" in a)]
        if hosts:
            host = rng.choice(hosts)
            rel = "in" if "contain" in dict((k[0], k[2]) for k in kinds)[host] else "on"
            facts.append(f"({rel} {name} {host})")
            placed.add(name)
            occupied.add(host)
    for name in objects:
        if name not in placed:
            facts.append(f"(on-table {name})")
        if name not in occupied:
            facts.append(f"(empty {name})")
    facts.append("(hand-empty)")
    # Goal: two to four clauses over the scene, some existential.
    clauses, variables, used = [], [], set()
    graspable = [k[0] for k in kinds if "grasp" in k[2]]
    for _ in range(rng.randint(2, 4)):
        # Each object in one clause at most (one object per container, one in the hand, as the domain has it).
        graspable = [g for g in graspable if g not in used]
        kind = rng.choice(["in", "on", "pound", "cut", "scoop", "in-any"])
        if kind in ("in", "on") and graspable:
            hosts = [k[0] for k in kinds if ("contain" if kind == "in" else "support") in k[2]]
            hosts = [h for h in hosts if h not in used]
            if hosts:
                x, host = rng.choice(graspable), rng.choice(hosts)
                used.update([x, host])
                clauses.append(f"({kind} {x} {host})")
        elif kind == "in-any" and graspable:
            v = f"?c{len(variables) + 1}"
            variables.append(v)
            x = rng.choice(graspable)
            used.add(x)
            clauses.append(f"(in {x} {v})")
        elif kind in ("pound", "cut", "scoop"):
            v = f"?t{len(variables) + 1}"
            variables.append(v)
            predicate, prop = {"pound": ("pounded", "peg"), "cut": ("severed", "string"),
                               "scoop": ("scooped", "beans")}[kind]
            clauses.append(f"({predicate} {prop} {v})")
    if not clauses:
        clauses.append(f"(held {objects[0]})")
    body = clauses[0] if len(clauses) == 1 else "(and " + " ".join(clauses) + ")"
    goal = f"(exists ({' '.join(v + ' - item' for v in variables)}) {body})" if variables else body
    init = "\n    ".join(facts)
    return (f"(define (problem random)\n  (:domain affordance)\n  (:objects {' '.join(objects)} - item "
            f"{' '.join(props)} - prop)\n  (:init\n    {init})\n  (:goal {goal}))\n")


def run_affctx(affctx, problem, search, out):
    r = subprocess.run([affctx, "plan", "--domain", DOMAIN, "--problem", problem, "--search", search,
                        "--max-seconds", "30", "--out", out], capture_output=True, text=True)
    text = r.stdout + r.stderr
    if "unsolvable" in text:
        return "unsolvable", None
    m = re.search(r"cost (\d+) \(validated\)", text)
    if r.returncode != 0 or not m:
        return "error: " + text.strip().splitlines()[-1] if text.strip() else "error", None
    return "solved", int(m.group(1))


def run_fast_downward(fd, problem, optimal, work):
    args = [fd] + ([] if optimal else ["--alias", "lama-first"]) + ["--plan-file", os.path.join(work, "sas_plan"),
                                                                     DOMAIN, problem]
    if optimal:
        args += ["--search", "astar(blind())"]
    r = subprocess.run(args, capture_output=True, text=True, cwd=work, timeout=300)
    if r.returncode in (10, 11, 12) and "Completely explored" in r.stdout + r.stderr or r.returncode in (10, 11):
        return "unsolvable", None, None
    plan = os.path.join(work, "sas_plan")
    if r.returncode != 0 or not os.path.exists(plan):
        return f"error (exit {r.returncode})", None, None
    steps = [l for l in open(plan) if l.strip() and not l.startswith(";")]
    return "solved", len(steps), plan


def validate(val, problem, plan):
    r = subprocess.run([val, DOMAIN, problem, plan], capture_output=True, text=True)
    return r.returncode == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--affctx", default=os.path.join(ROOT, "build", "affctx"))
    ap.add_argument("--problems", type=int, default=40)
    ap.add_argument("--max-objects", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=None, help="keep the problems and plans here (default: a temporary folder)")
    args = ap.parse_args()
    fd = shutil.which("fast-downward.py") or shutil.which("fast-downward")
    val = shutil.which("Validate")
    print(f"built-in: {args.affctx}; Fast Downward: {fd or 'not on PATH'}; VAL: {val or 'not on PATH'}")
    out = args.out or tempfile.mkdtemp(prefix="affctx-planners-")
    os.makedirs(out, exist_ok=True)
    rng = random.Random(args.seed)
    problems_bad = 0
    counts = {"solved": 0, "unsolvable": 0}
    for k in range(args.problems):
        n = rng.randint(2, args.max_objects)
        work = os.path.join(out, f"p{k:03d}")
        os.makedirs(work, exist_ok=True)
        problem = os.path.join(work, "problem.pddl")
        with open(problem, "w") as f:
            f.write(make_problem(rng, n))
        results = {}
        results["astar"] = run_affctx(args.affctx, problem, "astar", os.path.join(work, "astar.txt"))
        results["greedy"] = run_affctx(args.affctx, problem, "greedy", os.path.join(work, "greedy.txt"))
        plans = {name: os.path.join(work, name + ".txt") for name in ("astar", "greedy")}
        if fd:
            s, c, p = run_fast_downward(fd, problem, True, work)
            results["fd-astar"] = (s, c)
            if p:
                shutil.copy(p, os.path.join(work, "fd-astar.txt"))
                plans["fd-astar"] = os.path.join(work, "fd-astar.txt")
            s, c, p = run_fast_downward(fd, problem, False, work)
            results["fd-lama"] = (s, c)
            if p:
                shutil.copy(p, os.path.join(work, "fd-lama.txt"))
                plans["fd-lama"] = os.path.join(work, "fd-lama.txt")
        bad = []
        statuses = {s for s, _ in results.values() if not s.startswith("error")}
        if len(statuses) > 1:
            bad.append("planners disagree on solvability")
        optimal = [c for name, (s, c) in results.items() if name in ("astar", "fd-astar") and c is not None]
        if len(set(optimal)) > 1:
            bad.append("optimal costs differ")
        for name, (s, c) in results.items():
            if s.startswith("error"):
                bad.append(f"{name}: {s}")
            if val and c is not None and not validate(val, problem, plans[name]):
                bad.append(f"VAL rejects {name}'s plan")
        status = results["astar"][0]
        counts[status] = counts.get(status, 0) + 1
        problems_bad += bool(bad)
        line = "  ".join(f"{name} {s if c is None else c}" for name, (s, c) in results.items())
        print(f"p{k:03d} n={n:2d}  {line}" + ("  <-- " + "; ".join(bad) if bad else ""))
    print(f"{args.problems} problems ({counts.get('solved', 0)} solved, {counts.get('unsolvable', 0)} unsolvable): "
          f"{problems_bad} with a disagreement; files in {out}")
    return 1 if problems_bad else 0


if __name__ == "__main__":
    sys.exit(main())
