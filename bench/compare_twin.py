#!/usr/bin/env python3
"""Whole-network speed: rag6d against its PyTorch twin (tools/rag6d_twin) on a training step of
tiny.json (batch 16) and cpu.json (batch 4) and the forward of one paper.json crop, at 1 and 2
threads, with the peak memory (RSS) of each process. Prints a markdown table (docs/performance.md).

    bench/compare_twin.py [--bench build/bench/rag6d-bench] [--rag6d build/apps/rag6d]
                          [--cases tiny,cpu,paper] [--threads 1,2] [--rounds 3] [--repeat 3]
                          [--pause-pids FILE]

Ours is `rag6d-bench --step CONFIG --batch B` (`--forward-only` for paper); the twin is
tools/rag6d_twin/bench_step.py on the same shapes, once per attention formulation Debian's
PyTorch 1.13 offers (it has no public scaled_dot_product_attention and no fused CPU kernel):
"matmul" (softmax(q k^T / sqrt(d)) v) and "sdpa" (the private F._scaled_dot_product_attention).
The runs alternate (ours, twin matmul, twin sdpa, ours, ...) for --rounds rounds; the table has
the median over the rounds and every round's value. 1 thread runs are pinned to CPU 0. The twin
runs with OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE removed and OMP_NUM_THREADS /
OPENBLAS_NUM_THREADS set to the thread count, as compare_pytorch.py runs PyTorch, and with
OMP_WAIT_POLICY=PASSIVE: on a machine with other work, OpenMP's default spinning made the
twin's 2-thread tiny step 78 s instead of 4.5 s. Peak RSS is
the process's (rusage of that child), the twin's including the Python interpreter and torch
(about 0.3 GB before the model). --pause-pids FILE stops the processes listed in FILE (SIGSTOP)
during each timed run and resumes them (SIGCONT) after it, also on an error or an interrupt.
"""
import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TWIN_STEP = os.path.join(ROOT, "tools", "rag6d_twin", "bench_step.py")
CASES = {  # name: (config, batch, forward only)
    "tiny": ("configs/tiny.json", 16, False),
    "cpu": ("configs/cpu.json", 4, False),
    "paper": ("configs/paper.json", 1, True),
}
FORMULATIONS = ("matmul", "sdpa")


class Paused:
    """SIGSTOP to the processes of a pid file while inside, SIGCONT after (always)."""

    def __init__(self, pid_file):
        self.pids = []
        if pid_file and os.path.exists(pid_file):
            with open(pid_file) as f:
                self.pids = [int(p) for p in f.read().split()]

    def _send(self, sig):
        for pid in self.pids:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass

    def __enter__(self):
        self._send(signal.SIGSTOP)

    def __exit__(self, *exc):
        self._send(signal.SIGCONT)


def run_measured(cmd, env):
    """-> (the JSON it prints, its peak RSS in MB)."""
    with tempfile.TemporaryFile("w+") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.PIPE, env=env, text=True)
        err = proc.stderr.read()
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{err}")
        out.seek(0)
        return json.loads(out.read()), usage.ru_maxrss / 1024


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bench", default=os.path.join(ROOT, "build", "bench", "rag6d-bench"))
    p.add_argument("--rag6d", default=os.path.join(ROOT, "build", "apps", "rag6d"))
    p.add_argument("--python", default="/usr/bin/python3", help="python3 with torch")
    p.add_argument("--cases", default="tiny,cpu,paper")
    p.add_argument("--threads", default="1,2")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--pause-pids", default="", help="processes to stop while each run is timed")
    a = p.parse_args()
    paused = Paused(a.pause_pids)
    stopped = lambda *_: sys.exit("interrupted")  # noqa: E731  (leaves the with-block: SIGCONT)
    signal.signal(signal.SIGTERM, stopped)
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    print(f"commit {commit}; load average before: {os.getloadavg()[0]:.2f}", file=sys.stderr)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.cases.split(","):
            config, batch, forward_only = CASES[name]
            config = os.path.join(ROOT, config)
            resolved = os.path.join(tmp, name + ".json")
            with open(resolved, "w") as f:
                f.write(subprocess.run([a.rag6d, "config", "--check", config], check=True, capture_output=True,
                                       text=True).stdout)
            key_ours = "forward_one_crop_unfolded_ms" if forward_only else "train_step_ms"
            key_twin = "forward_one_crop_unfolded_ms" if forward_only else "train_step_ms"
            for threads in (int(t) for t in a.threads.split(",")):
                pin = ["taskset", "-c", "0"] if threads == 1 else []
                common = ["--batch", str(batch), "--threads", str(threads), "--repeat", str(a.repeat)]
                common += ["--forward-only"] if forward_only else []
                twin_env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")}
                twin_env.update(OMP_NUM_THREADS=str(threads), OPENBLAS_NUM_THREADS=str(threads),
                                OMP_WAIT_POLICY="PASSIVE")
                runs = {"ours": [], **{f: [] for f in FORMULATIONS}}
                for r in range(a.rounds):
                    with paused:
                        load = os.getloadavg()[0]
                        runs["ours"].append(run_measured(pin + [a.bench, "--step", config] + common, os.environ))
                    for f in FORMULATIONS:
                        with paused:
                            runs[f].append(run_measured(pin + [a.python, TWIN_STEP, "--config", resolved,
                                                               "--attention", f] + common, twin_env))
                    blas = runs[FORMULATIONS[0]][-1][0]["blas"]
                    if blas != "OpenBLAS":
                        sys.exit(f"the twin's matmuls ran on {blas}, not OpenBLAS: its times would not show "
                                 "PyTorch at its best (apt-get install libopenblas0-pthread)")
                    # Every round's numbers at once, so that an interrupted comparison keeps them.
                    got = {k: (v[-1][0].get(key_ours if k == "ours" else key_twin), round(v[-1][1])) for k, v in runs.items()}
                    print(f"{name}, {threads} thread(s): round {r + 1} of {a.rounds} (load {load:.2f}): "
                          f"{json.dumps(got)}", file=sys.stderr)
                rows.append((name, batch, forward_only, threads, runs, key_ours, key_twin))
    print(f"commit {commit}, {a.rounds} alternating rounds, median of {a.repeat} runs each (ms); "
          f"load average after: {os.getloadavg()[0]:.2f}\n")
    print("| case | threads | rag6d ms | twin matmul ms | twin sdpa ms | rag6d / fastest twin | rag6d peak RSS MB "
          "| twin peak RSS MB | every round (rag6d // matmul // sdpa) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
    for name, batch, forward_only, threads, runs, key_ours, key_twin in rows:
        ours = [o[key_ours] for o, _ in runs["ours"]]
        twin = {f: [o[key_twin] for o, _ in runs[f]] for f in FORMULATIONS}
        fastest = min(FORMULATIONS, key=lambda f: statistics.median(twin[f]))
        what = f"{name}.json " + ("forward, 1 crop" if forward_only else f"training step, batch {batch}")
        rounds = " // ".join(" ".join(f"{x:.0f}" for x in v) for v in [ours] + [twin[f] for f in FORMULATIONS])
        print(f"| {what} | {threads} | {statistics.median(ours):.0f} | {statistics.median(twin['matmul']):.0f} | "
              f"{statistics.median(twin['sdpa']):.0f} | **{statistics.median(ours) / statistics.median(twin[fastest]):.2f}** | "
              f"{max(m for _, m in runs['ours']):.0f} | {max(m for _, m in runs[fastest]):.0f} | {rounds} |")


if __name__ == "__main__":
    main()
