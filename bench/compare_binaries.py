#!/usr/bin/env python3
"""Before/after timing of two or more rag6d-bench binaries on the same op cases.

    bench/compare_binaries.py OLD_BENCH NEW_BENCH [...] [--cases bench/cases.json] [--threads 2]
                              [--rounds 5] [--repeat 7] [--only NAME,...]

On a shared VM the machine's speed drifts by 10-20% over minutes, so two binaries are only
comparable when their runs alternate: each round runs every binary once, in order, on the same
cases. Prints, per case and timing, the median over the rounds for each binary and every round's
value. With --threads 1 every run is pinned to CPU 0 (`taskset -c 0`), as compare_pytorch.py does.
"""
import argparse
import os
import statistics
import subprocess
import sys


def run_once(bench, a):
    cmd = [bench, "--cases", a.cases, "--threads", str(a.threads), "--repeat", str(a.repeat)]
    if a.only:
        cmd += ["--only", a.only]
    if a.threads == 1:
        cmd = ["taskset", "-c", "0"] + cmd
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        sys.exit(f"{bench} failed (exit {done.returncode}):\n{done.stderr}")
    # The table on stderr: "name  forward  X (cpu)  [forward+backward  Y (cpu)]".
    times = {}
    for line in done.stderr.splitlines():
        tokens = line.replace("(", " ").replace(")", " ").split()
        for i, token in enumerate(tokens[1:-1], start=1):
            if token in ("forward", "forward+backward"):
                times[f"{tokens[0]} {token}"] = float(tokens[i + 1])
    if not times:
        sys.exit(f"{bench} printed no timings:\n{done.stderr}")
    return times


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("benches", nargs="+", help="rag6d-bench binaries, oldest first")
    p.add_argument("--cases", default=os.path.join(os.path.dirname(__file__), "cases.json"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--repeat", type=int, default=7)
    p.add_argument("--only", default="")
    a = p.parse_args()
    for bench in a.benches:
        if not os.access(bench, os.X_OK):
            sys.exit(f"not an executable: {bench}")
    runs = {bench: [] for bench in a.benches}
    for r in range(a.rounds):
        for bench in a.benches:
            runs[bench].append(run_once(bench, a))
        print(f"round {r + 1} of {a.rounds} done", file=sys.stderr)
    keys = list(runs[a.benches[0]][0])
    names = [f"`{b}`" for b in a.benches]
    print(f"{a.threads} threads, {a.rounds} alternating rounds, median of {a.repeat} runs each (ms)\n")
    print("| case | " + " | ".join(names) + " | every round |")
    print("| --- | " + " | ".join("---:" for _ in names) + " | --- |")
    for key in keys:
        values = [[run.get(key, float("nan")) for run in runs[b]] for b in a.benches]
        medians = " | ".join(f"{statistics.median(v):.3f}" for v in values)
        rounds = " // ".join(" ".join(f"{x:.2f}" for x in v) for v in values)
        print(f"| {key} | {medians} | {rounds} |")


if __name__ == "__main__":
    main()
