#!/usr/bin/python3
"""rag6d checkpoint <-> PyTorch file (docs/pytorch-twin.md):

  /usr/bin/python3 tools/rag6d_twin/export.py to-torch runs/run/checkpoint.safetensors model.pt
  /usr/bin/python3 tools/rag6d_twin/export.py to-rag6d model.pt checkpoint.safetensors

model.pt is torch.save of {"state_dict": the model's state dict (rag6d's names and order, the
twin's Rag6dTwin.load_state_dict takes it; num_batches_tracked as int64, as PyTorch keeps it),
"optimizer": rag6d's Adam state under its own keys (state.<group>.<index>.exp_avg, ...),
"metadata": the checkpoint's metadata (step, loss, config: the run config, rng)}. to-rag6d writes
the checkpoint back (atomically); a round trip gives the same tensors and metadata.
"""
import argparse
import collections
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rag6d_twin import files  # noqa: E402


def to_torch(checkpoint, out):
    model, optimizer, meta = files.load_checkpoint(checkpoint)
    state = collections.OrderedDict(
        (k, t.to(torch.int64) if k.endswith("num_batches_tracked") else t) for k, t in model.items())
    metadata = {k: v for k, v in meta.items() if k != "format"}
    tmp = out + ".tmp"
    torch.save({"state_dict": state, "optimizer": optimizer, "metadata": metadata}, tmp)
    os.replace(tmp, out)


def to_rag6d(pt, out):
    saved = torch.load(pt, map_location="cpu")
    if not isinstance(saved, dict) or "state_dict" not in saved or "metadata" not in saved:
        raise ValueError(f"{pt}: not an export of export.py to-torch (needs 'state_dict' and 'metadata')")
    files.save_checkpoint(out, saved["state_dict"], saved.get("optimizer", {}), saved["metadata"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="direction", required=True)
    a = sub.add_parser("to-torch", help="rag6d checkpoint (.safetensors) -> PyTorch file (.pt)")
    a.add_argument("checkpoint")
    a.add_argument("out")
    b = sub.add_parser("to-rag6d", help="PyTorch file (.pt) from to-torch -> rag6d checkpoint")
    b.add_argument("pt")
    b.add_argument("out")
    args = ap.parse_args()
    try:
        if args.direction == "to-torch":
            to_torch(args.checkpoint, args.out)
        else:
            to_rag6d(args.pt, args.out)
    except (OSError, ValueError, KeyError) as e:
        print(f"export.py: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
