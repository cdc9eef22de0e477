#!/usr/bin/python3
"""Times the twin as rag6d-bench --step times rag6d (bench/network_step.h), on the same random
inputs' shapes: one training step (forward at the batch size, InfoNCE with the config's n_pos /
n_neg and key noise + mask loss, backward, Adam) and the eval-mode forward of one crop (no grad,
batch norms not folded). Prints JSON like rag6d-bench. Run by bench/compare_twin.py.

  /usr/bin/python3 tools/rag6d_twin/bench_step.py --config RESOLVED.json [--batch B] [--threads T]
      [--repeat R] [--forward-only] [--attention matmul|sdpa]

RESOLVED.json is a run config with every key, as `rag6d config --check CONFIG` prints it.
"""
import argparse
import json
import os
import statistics
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rag6d_twin.layers import ATTENTION_FORMULATIONS  # noqa: E402
from rag6d_twin.network import Rag6dTwin, normalize_imagenet  # noqa: E402
from rag6d_twin.training import make_adam, train_step  # noqa: E402


def median_ms(run, repeat):
    run()  # warm-up, as rag6d-bench
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def random_batch(config, batch, gen):
    S, t = config["model"]["crop"], config["train"]
    return {"images": normalize_imagenet(torch.rand(batch, 3, S, S, generator=gen)),
            "masks": torch.zeros(batch, 1, S, S), "whole_masks": torch.zeros(batch, 1, S, S), "obj_ids": [1] * batch,
            "samples": [{"pixels": torch.randint(0, S * S, (t["n_pos"],), generator=gen),
                         "positive_coords": torch.rand(t["n_pos"], 3, generator=gen),
                         "negative_coords": torch.rand(t["n_neg"], 3, generator=gen)} for _ in range(batch)]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True)
    ap.add_argument("--batch", type=int, default=0, help="0: the config's train.batch")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--forward-only", action="store_true")
    ap.add_argument("--attention", default="matmul", choices=ATTENTION_FORMULATIONS)
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    with open(args.config) as f:
        config = json.load(f)
    gen = torch.Generator().manual_seed(3)
    kb, D = config["kb"], config["model"]["vit"]["embed_dim"]
    p = torch.randn(kb["points"], 3, generator=gen)
    knowledge = {1: {"points": p / p.norm(dim=1, keepdim=True), "colors": torch.rand(kb["points"], 3, generator=gen),
                     "features": torch.randn(kb["points"], D, generator=gen)}}
    model = Rag6dTwin(config, knowledge)
    model.set_attention(args.attention)
    out = {"config": args.config, "threads": torch.get_num_threads(), "attention": args.attention}
    if not args.forward_only:
        batch = args.batch or config["train"]["batch"]
        model.train()
        b, adam, lr = random_batch(config, batch, gen), make_adam(model, config["train"]["lr"]), config["train"]["lr"]
        out.update(batch=batch, train_step_ms=median_ms(lambda: train_step(model, adam, b, config["train"], 10 ** 6, lr),
                                                        args.repeat))
    model.eval()
    one = normalize_imagenet(torch.rand(1, 3, config["model"]["crop"], config["model"]["crop"], generator=gen))

    def forward_one():
        with torch.no_grad():
            model(one, [1])

    out["forward_one_crop_unfolded_ms"] = median_ms(forward_one, args.repeat)
    # Debian's torch calls libblas.so.3, whichever library the alternatives system points it at; the
    # reference BLAS is single-threaded and many times slower than OpenBLAS.
    with open("/proc/self/maps") as maps:
        mapped = maps.read()
    out["blas"] = "OpenBLAS" if "libopenblas" in mapped else "the reference BLAS" if "/blas/libblas" in mapped \
        else "another BLAS"
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
