#!/usr/bin/python3
"""Times the cases of `affctx bench ops` in PyTorch (Debian's python3-torch) and prints ours / torch per case.

Usage: scripts/compare_torch.py [path/to/affctx] [--repeats N] [--rounds R] [--markdown]

PyTorch runs each case with 1 and with 2 threads and keeps the faster; affctx runs with 2 threads. Both report
the median of N timed runs after a warm-up. On a shared machine the load changes from minute to minute, so the
two are run alternately R times and each keeps its best round: both sides get the same treatment.
Run it with /usr/bin/python3 (Debian's torch lives there, not in a pyenv python).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

# Idle OpenMP threads spin by default; on a shared machine the spinning steals the cores the working threads
# need (2-3x slower here at 2 threads). Both sides get the passive policy, set before torch's libgomp loads.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def import_torch():
    try:
        import torch  # noqa: F401
    except ImportError:
        print("compare_torch: PyTorch is missing; installing Debian's python3-torch", file=sys.stderr)
        sudo = [] if os.geteuid() == 0 else ["sudo"]
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(sudo + ["apt-get", "update", "-qq"], check=True, env=env)
        subprocess.run(sudo + ["apt-get", "install", "-y", "-qq", "python3-torch"], check=True, env=env)
    import torch
    return torch


def dims(shape):
    return "[" + ",".join(str(d) for d in shape) + "]"


def cases(torch):
    """The same cases, keys and FLOP counts as apps/cmd_bench_ops.cpp."""
    F = torch.nn.functional
    out = []
    for c_in, c_out, h, w in [(64, 64, 120, 160), (128, 128, 60, 80), (256, 256, 30, 40), (512, 512, 15, 20),
                              (16, 16, 240, 320)]:
        xs, ws = (1, c_in, h, w), (c_out, c_in, 3, 3)
        out.append(("conv2d", f"{dims(xs)} w{dims(ws)} s1 p1", [xs, ws, (c_out,)],
                    lambda x, wt, b: F.conv2d(x, wt, b, stride=1, padding=1)))
    xs, ws = (1, 128, 30, 30), (128, 128, 4, 4)
    out.append(("conv_transpose2d", f"{dims(xs)} w{dims(ws)} s2 p1", [xs, ws, (128,)],
                lambda x, wt, b: F.conv_transpose2d(x, wt, b, stride=2, padding=1)))
    out.append(("matmul", f"{dims((1024, 1024))}x{dims((1024, 1024))}", [(1024, 1024), (1024, 1024)],
                lambda a, b: a @ b))
    return out


def time_torch(torch, fn, shapes, repeats, warmup):
    gen = torch.Generator().manual_seed(42)
    inputs = [(torch.rand(s, generator=gen) * 2 - 1).requires_grad_(True) for s in shapes]
    seed = None
    fwd, bwd = [], []
    for r in range(warmup + repeats):
        for t in inputs:
            t.grad = None
        t0 = time.perf_counter()
        y = fn(*inputs)
        t1 = time.perf_counter()
        if seed is None:
            seed = torch.rand(y.shape, generator=gen) * 2 - 1
        y.backward(seed)
        t2 = time.perf_counter()
        if r >= warmup:
            fwd.append(t1 - t0)
            bwd.append(t2 - t1)
    return statistics.median(fwd), statistics.median(bwd)


def run_torch(torch, repeats, warmup):
    results = {}
    for op, shape, shapes, fn in cases(torch):
        best = None
        for threads in (1, 2):
            torch.set_num_threads(threads)
            f, b = time_torch(torch, fn, shapes, repeats, warmup)
            if best is None or f + b < best[0] + best[1]:
                best = (f, b, threads)
        results[(op, shape)] = best
    return results


def run_ours(binary, repeats, warmup):
    out = subprocess.run([binary, "bench", "ops", "--json", "--repeats", str(repeats), "--warmup", str(warmup),
                          "--threads", "2"], check=True, capture_output=True, text=True).stdout
    return {(c["op"], c["shape"]): (c["forward_s"], c["backward_s"]) for c in json.loads(out)}


def keep_best(best, new):
    for key, value in new.items():
        if key not in best or sum(value[:2]) < sum(best[key][:2]):
            best[key] = value


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary", nargs="?", default="build/affctx", help="the affctx executable")
    parser.add_argument("--repeats", type=int, default=10, help="timed runs per case (median)")
    parser.add_argument("--warmup", type=int, default=2, help="untimed runs per case first")
    parser.add_argument("--rounds", type=int, default=2, help="alternate torch and affctx this many times")
    parser.add_argument("--markdown", action="store_true", help="print a Markdown table (for docs/performance.md)")
    args = parser.parse_args()
    if not os.access(args.binary, os.X_OK):
        sys.exit(f"compare_torch: {args.binary} is not an executable; build it first (scripts/build.sh)")
    torch = import_torch()

    theirs, ours = {}, {}
    for _ in range(args.rounds):
        keep_best(theirs, run_torch(torch, args.repeats, args.warmup))
        keep_best(ours, run_ours(args.binary, args.repeats, args.warmup))

    rows = []
    for op, shape, _, _ in cases(torch):
        key = (op, shape)
        if key not in ours:
            sys.exit(f"compare_torch: affctx did not report the case {op} {shape}")
        tf, tb, threads = theirs[key]
        of, ob = ours[key]
        rows.append((op, shape, of, ob, tf, tb, threads, of / tf, ob / tb, (of + ob) / (tf + tb)))

    if args.markdown:
        print("| op | shape | ours fwd (s) | ours bwd (s) | torch fwd (s) | torch bwd (s) | torch threads "
              "| fwd ratio | bwd ratio | fwd+bwd ratio |")
        print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
        for r in rows:
            print(f"| {r[0]} | `{r[1]}` | {r[2]:.4f} | {r[3]:.4f} | {r[4]:.4f} | {r[5]:.4f} | {r[6]} "
                  f"| {r[7]:.2f} | {r[8]:.2f} | {r[9]:.2f} |")
    else:
        print(f"{'op':<17} {'shape':<38} {'ours f':>8} {'ours b':>8} {'torch f':>8} {'torch b':>8} {'thr':>3} "
              f"{'f ratio':>7} {'b ratio':>7} {'ratio':>6}")
        for r in rows:
            print(f"{r[0]:<17} {r[1]:<38} {r[2]:8.4f} {r[3]:8.4f} {r[4]:8.4f} {r[5]:8.4f} {r[6]:>3} "
                  f"{r[7]:7.2f} {r[8]:7.2f} {r[9]:6.2f}")
    worst = max(r[9] for r in rows if r[0].startswith("conv"))
    print(f"\nworst conv fwd+bwd ratio ours/torch: {worst:.2f} (target <= 1.5); torch {torch.__version__}, "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}")


if __name__ == "__main__":
    main()
