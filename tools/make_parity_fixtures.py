#!/usr/bin/env python3
"""Writes the PyTorch parity fixtures used by tests/nn/test_parity.cpp into tests/fixtures/.

Run by hand where PyTorch and torchvision are installed (Debian: apt-get install python3-torch
python3-torchvision), from the repository root:  python3 tools/make_parity_fixtures.py

Each fixture <case>.safetensors holds, in float32:
  param.<name>        the module's state_dict before the forward pass (PyTorch names)
  input.<name>        the inputs
  output.<name>       the outputs
  proj.<name>         a random tensor per output; the loss is sum over outputs of sum(output * proj)
  grad.input.<name>   d loss / d input
  grad.param.<name>   d loss / d parameter
  after.<name>        buffers after the forward pass (BatchNorm in training mode)
The resnet18 case does not store its 11.7M weights: they follow formula_fill() below, which the C++
test reproduces, and only a few parameter gradients are stored (the file stays small).
"""
import math
import os
import sys

import torch
import torch.nn as nn
import torchvision

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402
from dinov2_reference import DinoVisionTransformer  # noqa: E402

OUT_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "fixtures")


def randomise(module, gen):
    """Random parameters and BatchNorm statistics (defaults like zero biases would hide bugs)."""
    with torch.no_grad():
        for name, t in module.state_dict().items():
            if name.endswith("num_batches_tracked"):
                t.fill_(3)
            elif name.endswith("running_var"):
                t.copy_(torch.rand(t.shape, generator=gen) + 0.5)
            elif t.dim() >= 2:
                fan_in = t[0].numel()
                t.copy_((torch.rand(t.shape, generator=gen) * 2 - 1) / math.sqrt(fan_in))
            else:
                t.copy_(torch.randn(t.shape, generator=gen) * 0.5 + (1.0 if name.endswith(("weight", "gamma")) else 0.0))


def formula_fill(module):
    """Deterministic weights reproduced by the C++ test: s_j = sin(0.9137 j + 1.3 k + 0.5) for element
    j of the k-th state_dict entry; weights (rank >= 2) s * sqrt(3 / fan_in), running_var 0.75 + 0.25 s,
    other '.weight' 1 + 0.2 s, everything else 0.2 s; num_batches_tracked 0."""
    with torch.no_grad():
        for k, (name, t) in enumerate(module.state_dict().items()):
            if name.endswith("num_batches_tracked"):
                t.zero_()
                continue
            j = torch.arange(t.numel(), dtype=torch.float64)
            s = torch.sin(0.9137 * j + 1.3 * k + 0.5).reshape(t.shape)
            if t.dim() >= 2:
                v = s * math.sqrt(3.0 / t[0].numel())
            elif name.endswith("running_var"):
                v = 0.75 + 0.25 * s
            elif name.endswith("weight"):
                v = 1 + 0.2 * s
            else:
                v = 0.2 * s
            t.copy_(v.to(t.dtype))


def run_case(name, module, inputs, forward, gen, store_params=True, param_grads=None):
    """forward(module, **inputs) returns {output name: tensor}."""
    record = {}
    if store_params:
        for k, v in module.state_dict().items():
            record["param." + k] = v.detach().clone().float()
    leaves = {k: v.clone().requires_grad_(True) for k, v in inputs.items()}
    outputs = forward(module, **leaves)
    loss = 0
    for k, out in outputs.items():
        proj = torch.randn(out.shape, generator=gen)
        record["output." + k] = out.detach().clone()
        record["proj." + k] = proj
        loss = loss + (out * proj).sum()
    loss.backward()
    for k, v in leaves.items():
        record["input." + k] = v.detach().clone()
        record["grad.input." + k] = v.grad.clone()
    for k, p in module.named_parameters():
        if p.grad is not None and (param_grads is None or k in param_grads):
            record["grad.param." + k] = p.grad.clone()
    for k, b in module.named_buffers():
        record["after." + k] = b.detach().clone().float()
    path = os.path.join(OUT_DIR, name + ".safetensors")
    safetensors_io.save(record, path)
    print(f"{path}: {sum(v.numel() for v in record.values())} values")


def resnet_outputs(m, x):
    out = {}
    y = m.relu(m.bn1(m.conv1(x)))
    out["conv1"] = y
    y = m.maxpool(y)
    for i in range(1, 5):
        y = getattr(m, f"layer{i}")(y)
        out[f"layer{i}"] = y
    out["pool"] = torch.flatten(m.avgpool(y), 1)
    return out


def main():
    os.makedirs(OUT_DIR, exist_ok=True)
    gen = torch.Generator().manual_seed(20240611)
    rnd = lambda *shape: torch.randn(*shape, generator=gen)  # noqa: E731
    single = lambda m, x: {"y": m(x)}  # noqa: E731

    m = nn.Linear(5, 7)
    randomise(m, gen)
    run_case("linear", m, {"x": rnd(3, 4, 5)}, single, gen)

    m = nn.Conv2d(4, 6, kernel_size=3, stride=2, padding=2, dilation=2, groups=2)
    randomise(m, gen)
    run_case("conv2d_groups", m, {"x": rnd(2, 4, 9, 8)}, single, gen)

    m = nn.ConvTranspose2d(4, 6, kernel_size=3, stride=2, padding=1, output_padding=1, groups=2)
    randomise(m, gen)
    run_case("conv_transpose2d", m, {"x": rnd(2, 4, 5, 6)}, single, gen)

    m = nn.LayerNorm(6, eps=1e-6)
    randomise(m, gen)
    run_case("layer_norm", m, {"x": rnd(2, 3, 6)}, single, gen)

    m = nn.Conv1d(4, 6, kernel_size=3, stride=2, padding=1, groups=2)
    randomise(m, gen)
    run_case("conv1d", m, {"x": rnd(2, 4, 9)}, single, gen)

    m = nn.GroupNorm(2, 6)
    randomise(m, gen)
    run_case("group_norm", m, {"x": rnd(2, 6, 3, 4)}, single, gen)

    for mode in ("train", "eval"):
        m = nn.BatchNorm2d(4)
        randomise(m, gen)
        m.train(mode == "train")
        run_case(f"batch_norm2d_{mode}", m, {"x": rnd(3, 4, 5, 5) * 2 + 1}, single, gen)
    m = nn.BatchNorm1d(4)
    randomise(m, gen)
    run_case("batch_norm1d_train", m, {"x": rnd(3, 4, 7)}, single, gen)

    attend = lambda m, query, key, value: {"y": m(query, key, value, need_weights=False)[0]}  # noqa: E731
    m = nn.MultiheadAttention(8, 2, batch_first=True)
    randomise(m, gen)
    run_case("mha_cross_fused", m, {"query": rnd(2, 3, 8), "key": rnd(2, 5, 8), "value": rnd(2, 5, 8)}, attend, gen)
    m = nn.MultiheadAttention(8, 2, batch_first=True, kdim=6, vdim=5)
    randomise(m, gen)
    run_case("mha_cross_kdim", m, {"query": rnd(2, 3, 8), "key": rnd(2, 5, 6), "value": rnd(2, 5, 5)}, attend, gen)

    # 3 blocks, trained on 16x16 (a 4x4 grid), run at 12x20 (3x5): the offset-0.1 bicubic path.
    m = DinoVisionTransformer(16, 4, 16, 3, 2, 4.0, 0, 0.1, False)
    randomise(m, gen)
    run_case("vit_offset", m, {"x": rnd(2, 3, 12, 20)}, lambda m, x: m(x), gen)
    # 2 blocks with 2 registers, run at 24x8 (6x2: up- and downsampling): the antialiased path.
    m = DinoVisionTransformer(16, 4, 16, 2, 2, 2.0, 2, 0.0, True)
    randomise(m, gen)
    run_case("vit_registers", m, {"x": rnd(1, 3, 24, 8)}, lambda m, x: m(x), gen)

    m = torchvision.models.resnet18()
    formula_fill(m)
    m.eval()
    keep = {"conv1.weight", "bn1.weight", "layer1.0.conv1.weight", "layer2.0.downsample.0.weight",
            "layer3.1.bn2.bias", "layer4.1.bn2.weight"}
    run_case("resnet18", m, {"x": rnd(1, 3, 40, 56)}, resnet_outputs, gen, store_params=False, param_grads=keep)

    down = nn.Sequential(nn.Conv2d(32, 64, 1, stride=2, bias=False), nn.BatchNorm2d(64))
    m = torchvision.models.resnet.Bottleneck(32, 16, stride=2, downsample=down, groups=4, base_width=8)
    randomise(m, gen)
    m.train()
    run_case("bottleneck_grouped", m, {"x": rnd(2, 32, 7, 6)}, single, gen)


if __name__ == "__main__":
    main()
