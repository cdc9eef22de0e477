#!/usr/bin/env python3
"""End-to-end check that converted PyTorch weights give PyTorch's numbers through `rag6d forward`.

For randomly initialised torchvision resnet34 and resnext50_32x4d and two small DINOv2 ViTs (with
and without registers): save the state dict as PyTorch does, convert it with convert_weights.py,
run `rag6d forward` on a random non-square input and compare every output with PyTorch's. The
ViT without registers is also saved under Hugging Face's names (facebook/dinov2-*, with separate
query/key/value) to check the --format hf-dinov2 renaming.

  python3 tools/check_forward_parity.py --rag6d build/apps/rag6d [--work /tmp/rag6d_parity]
"""
import argparse
import json
import os
import re
import subprocess
import sys

import torch
import torchvision

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import safetensors_io  # noqa: E402
from dinov2_reference import DinoVisionTransformer  # noqa: E402
from make_parity_fixtures import resnet_outputs  # noqa: E402

TOLERANCE = 1e-4


def randomise_batch_norm(model, gen):
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.copy_(torch.randn(m.num_features, generator=gen) * 0.1)
                m.running_var.copy_(torch.rand(m.num_features, generator=gen) + 0.5)
                m.weight.copy_(torch.rand(m.num_features, generator=gen) + 0.5)
                m.bias.copy_(torch.randn(m.num_features, generator=gen) * 0.1)


def to_hf_names(sd):
    """The official DINOv2 names as transformers' Dinov2Model spells them."""
    out = {}
    for k, v in sd.items():
        m = re.match(r"^blocks\.(\d+)\.(.*)$", k)
        if m:
            i, rest = m.groups()
            if rest.startswith("attn.qkv."):
                kind = rest.split(".")[-1]
                for part, t in zip(("query", "key", "value"), v.chunk(3, 0)):
                    out[f"encoder.layer.{i}.attention.attention.{part}.{kind}"] = t
                continue
            rest = re.sub(r"^attn\.proj\.", "attention.output.dense.", rest)
            rest = re.sub(r"^ls([12])\.gamma$", r"layer_scale\1.lambda1", rest)
            out[f"encoder.layer.{i}.{rest}"] = v
            continue
        k = {"cls_token": "embeddings.cls_token", "mask_token": "embeddings.mask_token",
             "pos_embed": "embeddings.position_embeddings"}.get(k, k)
        k = re.sub(r"^patch_embed\.proj\.", "embeddings.patch_embeddings.projection.", k)
        k = re.sub(r"^norm\.", "layernorm.", k)
        out[k] = v
    return out


def run_case(name, model, block, fmt, x, reference, rag6d, work):
    model.eval()
    pth = os.path.join(work, name + ".pth")
    torch.save(to_hf_names(model.state_dict()) if fmt == "hf-dinov2" else model.state_dict(), pth)
    weights = os.path.join(work, name + ".safetensors")
    subprocess.run([sys.executable, os.path.join(HERE, "convert_weights.py"), "--format", fmt, pth, weights],
                   check=True, stdout=subprocess.DEVNULL)
    block = dict(block, weights=name + ".safetensors")
    module = os.path.join(work, name + ".json")
    with open(module, "w") as f:
        json.dump(block, f)
    inp, out = os.path.join(work, name + "_in.safetensors"), os.path.join(work, name + "_out.safetensors")
    safetensors_io.save({"x": x}, inp)
    subprocess.run([rag6d, "forward", "--module", module, "--input", inp, "--output", out], check=True,
                   stdout=subprocess.DEVNULL)
    ours = safetensors_io.load(out)
    with torch.no_grad():
        expected = reference(model, x)
    worst = 0.0
    for key, e in expected.items():
        a = ours[key]
        assert a.shape == e.shape, f"{name} {key}: shape {tuple(a.shape)} vs {tuple(e.shape)}"
        rel = ((a - e).abs().max() / e.abs().max()).item()
        worst = max(worst, rel)
        print(f"  {name:18s} {key:20s} {str(tuple(e.shape)):22s} max rel. error {rel:.2e}")
    return worst


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rag6d", required=True, help="path to the rag6d program")
    parser.add_argument("--work", default="/tmp/rag6d_forward_parity", help="folder for the temporary files")
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    gen = torch.Generator().manual_seed(7)
    torch.manual_seed(7)
    worst = 0.0
    x = torch.randn(2, 3, 96, 128, generator=gen)
    for name, block in [("resnet34", {"arch": "resnet", "depth": 34}),
                        ("resnext50_32x4d", {"arch": "resnet", "depth": 50, "groups": 32, "width_per_group": 4})]:
        model = getattr(torchvision.models, name)()
        randomise_batch_norm(model, gen)
        worst = max(worst, run_case(name, model, block, "torchvision", x, resnet_outputs, args.rag6d, args.work))

    vit = lambda m, x: m(x)  # noqa: E731
    for name, registers, shape in [("dinov2_small", 0, (2, 3, 112, 84)), ("dinov2_small_reg", 4, (1, 3, 70, 126))]:
        # img_size 518 as the hub models (pos_embed for a 37 x 37 grid), resized to 8 x 6 and 5 x 9
        model = DinoVisionTransformer(518, 14, 64, 3, 4, 4.0, registers, 0.0 if registers else 0.1, registers > 0)
        with torch.no_grad():
            for p in model.parameters():
                p.copy_(torch.randn(p.shape, generator=gen) * 0.2 + (1.0 if p.dim() == 1 and p.shape[0] == 64 else 0))
        block = {"arch": "dinov2", "embed_dim": 64, "depth": 3, "heads": 4, "patch": 14, "mlp_ratio": 4.0,
                 "registers": registers}
        x = torch.randn(*shape, generator=gen)
        worst = max(worst, run_case(name, model, block, "dinov2", x, vit, args.rag6d, args.work))
        if not registers:
            worst = max(worst, run_case(name + "_hf", model, block, "hf-dinov2", x, vit, args.rag6d, args.work))
    print(f"worst relative error {worst:.2e} ({'PASS' if worst <= TOLERANCE else 'FAIL'} at {TOLERANCE:g})")
    sys.exit(0 if worst <= TOLERANCE else 1)


if __name__ == "__main__":
    main()
