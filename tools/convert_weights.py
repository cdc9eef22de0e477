#!/usr/bin/env python3
"""Converts pretrained PyTorch checkpoints to float32 safetensors with the original parameter names,
for rag6d's encoders (`"weights"` in a dinov2 or resnet JSON block; see docs/weights.md).

  python3 tools/convert_weights.py --format dinov2 dinov2_vits14_pretrain.pth dinov2_vits14.safetensors
  python3 tools/convert_weights.py --format hf-dinov2 facebook-dinov2-small/ dinov2_vits14.safetensors
  python3 tools/convert_weights.py --format torchvision resnet18-f37072fd.pth resnet18.safetensors

dinov2       an official hub checkpoint (torch.hub.load("facebookresearch/dinov2", ...).state_dict() or the
             downloaded *_pretrain.pth); chunked FSDP keys blocks.<chunk>.<i>.* become blocks.<i>.*
hf-dinov2    a Hugging Face facebook/dinov2-* model folder (model.safetensors or pytorch_model.bin) or
             file; renamed to the official names, query/key/value fused into qkv (rows q, k, v)
torchvision  a torchvision ResNet / ResNeXt state dict (fc.* is kept; rag6d ignores it)

Needs PyTorch (Debian: apt-get install python3-torch). Integer buffers (num_batches_tracked) are
stored as float32, as rag6d keeps them.
"""
import argparse
import os
import re
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402


def load_any(path):
    """A state dict from a .pth/.bin/.safetensors file or a Hugging Face model folder."""
    if os.path.isdir(path):
        for name in ("model.safetensors", "pytorch_model.bin"):
            if os.path.exists(os.path.join(path, name)):
                return load_any(os.path.join(path, name))
        sys.exit(f"{path}: no model.safetensors or pytorch_model.bin in this folder")
    if path.endswith(".safetensors"):
        return safetensors_io.load(path)
    obj = torch.load(path, map_location="cpu")
    for key in ("model", "state_dict", "teacher"):  # training checkpoints wrap the state dict
        if isinstance(obj, dict) and key in obj and isinstance(obj[key], dict):
            obj = obj[key]
    if not isinstance(obj, dict):
        sys.exit(f"{path}: expected a state dict, got {type(obj).__name__}")
    return obj


def from_dinov2(sd):
    out = {}
    for k, v in sd.items():
        k = re.sub(r"^(module\.|backbone\.)", "", k)
        k = re.sub(r"^blocks\.\d+\.(\d+)\.", r"blocks.\1.", k)  # block_chunks > 0
        if k.startswith("head."):
            continue
        out[k] = v
    if "blocks.0.mlp.w12.weight" in out:
        sys.exit("SwiGLU feed-forward (ViT-g/14) is not supported by rag6d's ViT")
    return out


HF_RENAMES = [
    (r"^embeddings\.cls_token$", "cls_token"),
    (r"^embeddings\.mask_token$", "mask_token"),
    (r"^embeddings\.register_tokens$", "register_tokens"),
    (r"^embeddings\.position_embeddings$", "pos_embed"),
    (r"^embeddings\.patch_embeddings\.projection\.", "patch_embed.proj."),
    (r"^encoder\.layer\.(\d+)\.norm([12])\.", r"blocks.\1.norm\2."),
    (r"^encoder\.layer\.(\d+)\.attention\.output\.dense\.", r"blocks.\1.attn.proj."),
    (r"^encoder\.layer\.(\d+)\.layer_scale([12])\.lambda1$", r"blocks.\1.ls\2.gamma"),
    (r"^encoder\.layer\.(\d+)\.mlp\.fc([12])\.", r"blocks.\1.mlp.fc\2."),
    (r"^layernorm\.", "norm."),
]


def from_hf_dinov2(sd):
    out, qkv = {}, {}
    for k, v in sd.items():
        k = re.sub(r"^dinov2\.", "", k)
        m = re.match(r"^encoder\.layer\.(\d+)\.attention\.attention\.(query|key|value)\.(weight|bias)$", k)
        if m:
            qkv.setdefault((m.group(1), m.group(3)), {})[m.group(2)] = v
            continue
        for pattern, replacement in HF_RENAMES:
            if re.match(pattern, k):
                out[re.sub(pattern, replacement, k)] = v
                break
        else:
            if k.startswith("classifier."):
                continue
            sys.exit(f"unknown Hugging Face DINOv2 key {k} (SwiGLU models are not supported)")
    for (block, kind), parts in qkv.items():
        out[f"blocks.{block}.attn.qkv.{kind}"] = torch.cat([parts["query"], parts["key"], parts["value"]], 0)
    if out.get("mask_token") is not None and out["mask_token"].dim() == 1:
        out["mask_token"] = out["mask_token"].unsqueeze(0)
    return out


def from_torchvision(sd):
    return {re.sub(r"^module\.", "", k): v for k, v in sd.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--format", required=True, choices=["dinov2", "hf-dinov2", "torchvision"])
    parser.add_argument("input", help="checkpoint file or Hugging Face model folder")
    parser.add_argument("output", help="safetensors file to write")
    args = parser.parse_args()
    convert = {"dinov2": from_dinov2, "hf-dinov2": from_hf_dinov2, "torchvision": from_torchvision}[args.format]
    tensors = {k: v.detach().float().contiguous() for k, v in convert(load_any(args.input)).items()}
    safetensors_io.save(tensors, args.output, {"source": os.path.basename(args.input), "format": args.format})
    params = sum(v.numel() for k, v in tensors.items() if "running_" not in k and "num_batches" not in k)
    print(f"wrote {args.output}: {len(tensors)} tensors, {params} values")


if __name__ == "__main__":
    main()
