#!/usr/bin/python3
"""Parity of the PyTorch twin with rag6d on whole training steps (ctest twin_parity_*; by hand
for other configs, docs/pytorch-twin.md):

  /usr/bin/python3 tools/rag6d_twin/parity.py --writer build/tests/write_twin_step \\
      --config configs/cpu.json [--variant surfemb] [--batch 4] [--work /tmp/twin_cpu]

write_twin_step runs rag6d on a random batch and knowledge base and writes the batch, the first
step's outputs and gradients and the checkpoints before and after the Adam steps; the twin loads
the same weights, recomputes and compares (relative L2 error of each tensor). In float32 (one
step): queries, mask logits (and whole-silhouette logits with model.whole_mask), keys and the
losses within 1e-4; the gradients' errors are printed. In float64 (`--steps` steps, the warm-up
schedule included): the same, every gradient within 1e-3 and every parameter and buffer after the
last step within 1e-3. Exit 0 when all agree, 1 when not, 77 (skip) without torch.
"""
import argparse
import json
import math
import os
import subprocess
import sys

try:
    import numpy  # noqa: F401  (torch's tensor <-> bytes conversion)
    import torch
except ImportError as e:
    print(f"SKIP: the PyTorch twin needs torch and numpy ({e}); scripts/install-deps.sh installs "
          "python3-torch and python3-numpy")
    sys.exit(77)

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rag6d_twin import files  # noqa: E402
from rag6d_twin.network import Rag6dTwin  # noqa: E402
from rag6d_twin.training import make_adam, trainable_parameters, train_step  # noqa: E402

import safetensors_io  # noqa: E402

OUTPUT_TOLERANCE, GRADIENT_TOLERANCE, PARAMETER_TOLERANCE = 1e-4, 1e-3, 1e-3
# Some gradients are zero in exact arithmetic (a bias followed by a batch norm, the keys' last
# bias under the softmax's shift invariance) and only roundoff in practice: a tensor is compared
# relative to at least sqrt(machine epsilon) of the norm of all tensors of its kind.
def zero_floor(tensors, dtype=None):
    tensors = list(tensors)
    eps = torch.finfo(dtype or tensors[0].dtype).eps
    return math.sqrt(eps) * math.sqrt(sum(norm(t) ** 2 for t in tensors))


def norm(t):
    return t.detach().double().norm().item()


def relative_error(ours, theirs, floor=0.0):
    diff = (ours.detach().double() - theirs.detach().double()).norm().item()
    scale = max(norm(theirs), floor)
    return diff / (scale if scale > 0 else 1.0)


class Report:
    """Worst relative error per kind of tensor; failures where a tolerance is given and exceeded."""

    def __init__(self, shown=1):
        self.worst, self.failures, self.shown = {}, [], shown

    def check(self, kind, name, ours, theirs, tolerance=None, floor=0.0):
        if tuple(ours.shape) != tuple(theirs.shape):
            self.failures.append(f"{kind} {name}: shape {tuple(ours.shape)} vs rag6d {tuple(theirs.shape)}")
            return
        e = relative_error(ours, theirs, floor)
        self.worst[kind] = sorted(self.worst.get(kind, []) + [(e, name)], reverse=True)[:self.shown]
        if tolerance is not None and not e <= tolerance:
            self.failures.append(f"{kind} {name}: relative error {e:.3g} > {tolerance:g}")

    def print(self, title):
        print(title)
        for kind, worst in sorted(self.worst.items()):
            print(f"  worst {kind:24s} relative error " + ", ".join(f"{e:.2e} ({name})" for e, name in worst))


def check_present(report, kind, name, ours, theirs, tolerance):
    """Compares when both sides have the tensor (the whole-mask ones exist with model.whole_mask only,
    the retrieval loss with train.retrieval_weight)."""
    if (ours is None) != (theirs is None):
        report.failures.append(f"{kind} {name}: only {'the twin' if theirs is None else 'rag6d'} has it")
    elif ours is not None:
        report.check(kind, name, ours, theirs, tolerance)


def twin_from_files(work, config, dtype):
    obj_ids = [1, 2]
    model = Rag6dTwin(config, files.load_knowledge_bases(os.path.join(work, "kb"), obj_ids)).to(dtype)
    state, _, _ = files.load_checkpoint(os.path.join(work, "initial.safetensors"))
    files.load_state(model, state, "initial.safetensors")
    if model.use_kb:
        model.vit.to(dtype)
        files.load_state(model.vit, safetensors_io.load(os.path.join(work, "vit.safetensors")), "vit.safetensors")
    return model


def batch_from(dump):
    B = dump["input.images"].shape[0]
    return {"images": dump["input.images"], "masks": dump["input.masks"], "whole_masks": dump.get("input.whole_masks"),
            "obj_ids": [int(i) for i in dump["input.obj_ids"]],
            "samples": [{"pixels": dump[f"input.pixels.{b}"].long(),
                         "positive_coords": dump[f"input.positive_coords.{b}"],
                         "negative_coords": dump[f"input.negative_coords.{b}"]} for b in range(B)]}


def compare(work, report, check_gradients):
    """Recomputes rag6d's steps in `work`; gradients and parameters fail the check only when
    check_gradients (else their worst errors are reported). Returns the twin's first gradients."""
    dump, meta = safetensors_io.load_with_metadata(os.path.join(work, "step.safetensors"))
    config = json.loads(meta["config"])
    model = twin_from_files(work, config, dump["input.images"].dtype)
    names = [n for n, _ in trainable_parameters(model)]
    if names != meta["trainable"].split(","):
        report.failures.append(f"trainable parameters differ in names or order: twin {names[:4]}..., rag6d "
                               f"{meta['trainable'].split(',')[:4]}...")
        return {}
    batch, train = batch_from(dump), config["train"]
    model.train()
    with torch.no_grad():
        for b, (obj, s) in enumerate(zip(batch["obj_ids"], batch["samples"])):
            report.check("output", f"keys.{b}", model.keys(obj, s["positive_coords"]), dump[f"output.keys.{b}"],
                         OUTPUT_TOLERANCE)
    adam = make_adam(model, train["lr"])
    steps, first_gradients = int(meta["steps"]), {}
    step_tolerance = PARAMETER_TOLERANCE if check_gradients else None
    for step in range(steps):
        losses = train_step(model, adam, batch, train, step, train["lr"])
        kind, tolerance = ("loss", OUTPUT_TOLERANCE) if step == 0 else ("loss after steps", step_tolerance)
        for name in ("infonce", "mask", "whole_mask", "retrieval"):
            check_present(report, kind, f"{name} step {step}", losses[name], dump.get(f"loss.{name}.{step}"),
                          tolerance)
        if step == 0:
            for name in ("queries", "mask_logits", "whole_mask_logits"):
                check_present(report, "output", name, losses[name], dump.get(f"output.{name}"), OUTPUT_TOLERANCE)
            theirs = {n: dump["grad." + n] for n in names if "grad." + n in dump}
            floor = zero_floor(theirs.values())
            first_gradients = {n: p.grad.clone() for n, p in trainable_parameters(model) if p.grad is not None}
            for name, p in trainable_parameters(model):
                if (name in theirs) != (p.grad is not None):
                    report.failures.append(f"gradient {name}: only one side has it")
                elif p.grad is not None:
                    report.check("gradient", name, p.grad, theirs[name],
                                 GRADIENT_TOLERANCE if check_gradients else None, floor)
    final, _, _ = files.load_checkpoint(os.path.join(work, "final.safetensors"))
    floor = zero_floor(t for t in final.values() if t.is_floating_point())
    for name, t in model.state_dict().items():
        report.check(f"state after {steps} steps", name, t, final[name], step_tolerance, floor)
    return first_gradients


def run(args, dtype, steps, check_gradients):
    work = os.path.join(args.work, dtype)
    subprocess.run([args.writer, args.config, work, "--variant", args.variant, "--batch", str(args.batch),
                    "--samples", str(args.samples), "--steps", str(steps), "--dtype", dtype]
                   + (["--set", args.set] if args.set else []), check=True)
    report = Report()
    gradients = compare(work, report, check_gradients)
    report.print(f"{args.config}{' + ' + args.set if args.set else ''} ({args.variant}, batch {args.batch}, {dtype}, {steps} Adam steps):")
    return report.failures, gradients


def float32_gradient_errors(args, twin32):
    """Each side's float32 gradients against rag6d's float64 ones (same weights and batch): which
    side a float32 difference comes from."""
    ours32, ref = (safetensors_io.load(os.path.join(args.work, d, "step.safetensors")) for d in ("f32", "f64"))
    ref = {k[len("grad."):]: t for k, t in ref.items() if k.startswith("grad.")}
    floor = zero_floor(ref.values(), torch.float32)
    report = Report(shown=3)
    for name, g in ref.items():
        report.check("rag6d float32 gradient", name, ours32["grad." + name], g, floor=floor)
        if name in twin32:
            report.check("twin float32 gradient", name, twin32[name], g, floor=floor)
    report.print("float32 gradients against rag6d's float64 gradients:")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--writer", required=True, help="build/tests/write_twin_step")
    ap.add_argument("--config", required=True)
    ap.add_argument("--variant", default="rag6d", choices=["rag6d", "surfemb"])
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--samples", type=int, default=256, help="n_pos = n_neg per image")
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    ap.add_argument("--work", required=True, help="folder for rag6d's files")
    ap.add_argument("--set", help="a JSON object merged into the config (write_twin_step --set)")
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    # float32 (the training precision): outputs and losses. float64: the same plus every gradient
    # and the state after the Adam steps, where float32 roundoff would blur the comparison (Adam
    # turns a roundoff-sized gradient into a full step).
    failures32, twin32 = run(args, "f32", 1, check_gradients=False)
    failures64, _ = run(args, "f64", args.steps, check_gradients=True)
    float32_gradient_errors(args, twin32)
    failures = failures32 + failures64
    for f in failures:
        print("FAIL", f)
    print("twin parity:", "FAILED" if failures else "ok")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
