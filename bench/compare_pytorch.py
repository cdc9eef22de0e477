#!/usr/bin/env python3
"""Runs the op cases of a cases file with PyTorch and with rag6d-bench, back to back at the same
thread count, and prints a markdown table: our median ms, PyTorch's, the ratio (ours / PyTorch)
and the GFLOP/s both reach on the cases with a FLOP count.

    bench/compare_pytorch.py [--cases bench/cases.json] [--threads 2] [--repeat 5] [--rounds 1]
                             [--cpus 0,1] [--bench build/bench/rag6d-bench] [--only NAME,...] [--peak GFLOPS]

PyTorch runs in a child process of /usr/bin/python3 (Debian's python3-torch) with OPENBLAS_CORETYPE
and OPENBLAS_L2_SIZE removed from its environment only, so that OpenBLAS picks its best kernels, and
OMP_NUM_THREADS / OPENBLAS_NUM_THREADS set to the thread count. Debian's torch calls whatever
libblas.so.3 points at: install libopenblas0-pthread for its matmuls to run on OpenBLAS (the script
says on stderr which BLAS they ran on, and warns when it is not OpenBLAS).
Each case is timed like rag6d-bench does it: one warm-up run, then the median wall time of
`repeat` runs of the forward (no grad), or of forward + backward of the output's sum (infonce:
of the loss) when the case has "backward": true.
With --rounds N both sides run N times, alternating (ours, PyTorch, ours, ...): the table gives the
median over the rounds of each side and the ratio of those, and the per-round ratios beside it, so
that a shared machine's drift shows. --cpus pins both to those CPUs (a VM's vCPUs can differ in
speed: pin single-thread comparisons to one).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

TORCH_RUNNER = r'''
import json, math, statistics, sys, time
import torch
import torch.nn.functional as F

cases, threads, repeat = json.loads(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
torch.set_num_threads(threads)
torch.manual_seed(0)

def leaf(shape, scale=1.0):
    return (torch.randn(*shape) * scale).requires_grad_()

def vit_block(c):
    B, L, D = c["x"]
    H, hidden = c["heads"], int(D * c["mlp_ratio"])
    n1, n2 = torch.nn.LayerNorm(D, eps=1e-6), torch.nn.LayerNorm(D, eps=1e-6)
    qkv, proj = torch.nn.Linear(D, 3 * D), torch.nn.Linear(D, D)
    fc1, fc2 = torch.nn.Linear(D, hidden), torch.nn.Linear(hidden, D)
    g1, g2 = torch.ones(D), torch.ones(D)
    x = leaf(c["x"])
    def forward():  # DINOv2 block: LayerScale after attention and MLP (PyTorch 1.13 has no SDPA)
        t = qkv(n1(x)).reshape(B, L, 3, H, D // H).permute(2, 0, 3, 1, 4)
        s = torch.softmax(t[0] @ t[1].transpose(-1, -2) * (D // H) ** -0.5, dim=-1)
        y = x + g1 * proj((s @ t[2]).transpose(1, 2).reshape(B, L, D))
        return y + g2 * fc2(F.gelu(fc1(n2(y))))
    return forward

def siren(c):
    x, w = leaf(c["x"]), c["widths"]
    dims = [c["x"][-1]] + w
    layers = [torch.nn.Linear(dims[i], dims[i + 1]) for i in range(len(w))]
    omega = c.get("omega0", 30.0)
    def forward():
        y = x
        for i, l in enumerate(layers):
            y = l(y)
            if i + 1 < len(layers):
                y = torch.sin(omega * y)
        return y
    return forward

def prepare(c):
    op = c["op"]
    if op == "matmul":
        a, b = leaf(c["a"]), leaf(c["b"])
        return lambda: a @ b
    if op == "conv2d":
        x, w = leaf(c["x"]), leaf(c["w"], 0.05)
        return lambda: F.conv2d(x, w, None, c.get("stride", 1), c.get("pad", 0), 1, c.get("groups", 1))
    if op == "conv1d":
        x, w = leaf(c["x"]), leaf(c["w"], 0.05)
        return lambda: F.conv1d(x, w, None, c.get("stride", 1), c.get("pad", 0), 1, c.get("groups", 1))
    if op == "attention":
        q, k, v = leaf(c["q"]), leaf(c["k"]), leaf(c["k"])
        scale = c["q"][-1] ** -0.5
        return lambda: torch.softmax(q @ k.transpose(-1, -2) * scale, dim=-1) @ v
    if op == "vit_block":
        return vit_block(c)
    if op == "layernorm":
        x, D = leaf(c["x"]), c["x"][-1]
        w, b = leaf([D]), leaf([D])
        return lambda: F.layer_norm(x, [D], w, b)
    if op == "siren":
        return siren(c)
    if op == "infonce":
        q, k = leaf(c["q"], 0.1), leaf(c["k"], 0.1)
        target = torch.zeros(c["q"][0] * c["q"][1], dtype=torch.long)
        return lambda: F.cross_entropy((q @ k.transpose(1, 2)).reshape(-1, c["k"][1]), target)
    if op == "upsample_bilinear":
        x = leaf(c["x"])
        return lambda: F.interpolate(x, scale_factor=2, mode="bilinear", align_corners=c.get("align_corners", False))
    raise SystemExit("unknown op " + op)

def median_ms(run):
    run()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run()
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times)

out = {}
for c in cases:
    forward = prepare(c)
    if c.get("backward", False) and c["op"] != "vit_block":
        def both():
            y = forward()
            (y if c["op"] == "infonce" else y.sum()).backward()
        out[c["name"]] = median_ms(both)
    else:
        with torch.no_grad():
            out[c["name"]] = median_ms(forward)
# Which BLAS the matmuls ran on (Debian's torch calls libblas.so.3, whichever library the
# alternatives system points that at): the one whose shared object is mapped.
with open("/proc/self/maps") as maps:
    mapped = maps.read()
blas = "OpenBLAS" if "libopenblas" in mapped else "BLIS" if "libblis" in mapped else "MKL" if "libmkl" in mapped else \
    "the reference BLAS" if "/blas/libblas" in mapped else "an unknown BLAS"
print(json.dumps({"times": out, "blas": blas}))
'''


def flops(c):
    """Nominal FLOPs of the case (forward, plus backward when timed), or None."""
    def prod(s):
        p = 1
        for v in s:
            p *= v
        return p
    op, bwd = c["op"], c.get("backward", False) and c["op"] != "vit_block"
    if op == "matmul":
        f = 2 * prod(c["a"]) * c["b"][-1]
    elif op in ("conv2d", "conv1d"):
        x, w = c["x"], c["w"]
        stride, pad = c.get("stride", 1), c.get("pad", 0)
        spatial = [(n + 2 * pad - k) // stride + 1 for n, k in zip(x[2:], w[2:])]
        f = 2 * x[0] * w[0] * prod(spatial) * prod(w[1:])
    elif op == "attention":
        q, k = c["q"], c["k"]
        f = 4 * q[0] * q[1] * q[2] * k[2] * q[3]
    elif op == "infonce":
        q, k = c["q"], c["k"]
        f = 2 * q[0] * q[1] * k[1] * q[2]
    elif op == "vit_block":
        B, L, D = c["x"]
        hidden = D * c["mlp_ratio"]
        f = 2 * B * L * (3 * D * D + D * D + 2 * D * hidden) + 4 * B * L * L * D
    elif op == "siren":
        dims = [c["x"][-1]] + c["widths"]
        f = 2 * c["x"][0] * sum(dims[i] * dims[i + 1] for i in range(len(dims) - 1))
    else:
        return None
    return 3 * f if bwd else f  # backward: two products of the forward's size


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cases", default=os.path.join(here, "cases.json"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--bench", default=os.path.join(here, "..", "build", "bench", "rag6d-bench"))
    p.add_argument("--rounds", type=int, default=1)
    p.add_argument("--cpus", default="", help="comma-separated CPU numbers to pin both sides to")
    p.add_argument("--only", default="")
    p.add_argument("--peak", type=float, default=0, help="machine FP32 peak in GFLOP/s, for a %% of peak column")
    a = p.parse_args()
    with open(a.cases) as f:
        cases = json.load(f)
    if a.only:
        wanted = set(a.only.split(","))
        cases = [c for c in cases if c["name"] in wanted]

    if a.cpus:
        os.sched_setaffinity(0, {int(c) for c in a.cpus.split(",")})  # inherited by both children
    ours_cmd = [a.bench, "--cases", a.cases, "--threads", str(a.threads), "--repeat", str(a.repeat)]
    if a.only:
        ours_cmd += ["--only", a.only]
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")}
    env["OMP_NUM_THREADS"] = env["OPENBLAS_NUM_THREADS"] = str(a.threads)
    torch_cmd = ["/usr/bin/python3", "-c", TORCH_RUNNER, json.dumps(cases), str(a.threads), str(a.repeat)]
    ours_rounds, theirs_rounds = [], []
    for _ in range(a.rounds):
        ours_rounds.append(json.loads(subprocess.run(ours_cmd, check=True, stdout=subprocess.PIPE).stdout))
        torch_out = json.loads(subprocess.run(torch_cmd, check=True, stdout=subprocess.PIPE, env=env).stdout)
        theirs_rounds.append(torch_out["times"])
    ours = {c["name"]: statistics.median(r[c["name"]] for r in ours_rounds) for c in cases}
    theirs = {c["name"]: statistics.median(r[c["name"]] for r in theirs_rounds) for c in cases}
    print("PyTorch's matmuls ran on %s" % torch_out["blas"], file=sys.stderr)
    if torch_out["blas"] != "OpenBLAS":
        print("warning: not OpenBLAS, so the matmul-based cases do not show PyTorch at its best; "
              "apt-get install libopenblas0-pthread", file=sys.stderr)

    print("| case | timed | rag6d ms | PyTorch ms | ratio | rag6d GFLOP/s | PyTorch GFLOP/s |" +
          (" rag6d % of peak |" if a.peak else "") + (" ratio per round |" if a.rounds > 1 else ""))
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: |" + (" ---: |" if a.peak else "") +
          (" --- |" if a.rounds > 1 else ""))
    for c in cases:
        n = c["name"]
        timed = "fwd+bwd" if c.get("backward", False) and c["op"] != "vit_block" else "fwd"
        f = flops(c)
        g_ours = f / (ours[n] * 1e6) if f else None
        g_theirs = f / (theirs[n] * 1e6) if f else None
        cells = [n, timed, "%.2f" % ours[n], "%.2f" % theirs[n], "%.2f" % (ours[n] / theirs[n]),
                 "%.0f" % g_ours if f else "", "%.0f" % g_theirs if f else ""]
        if a.peak:
            cells.append("%.0f%%" % (100 * g_ours / a.peak) if f else "")
        if a.rounds > 1:
            cells.append(" / ".join("%.2f" % (o[n] / t[n]) for o, t in zip(ours_rounds, theirs_rounds)))
        print("| " + " | ".join(cells) + " |")
    print("\n%d threads, load average %.1f at the end" % (a.threads, os.getloadavg()[0]), file=sys.stderr)


if __name__ == "__main__":
    main()
