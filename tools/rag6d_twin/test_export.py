#!/usr/bin/python3
"""Round trip of export.py (ctest twin_export_round_trip): a rag6d checkpoint (written by
write_twin_step for the parity test) -> .pt -> checkpoint gives the same tensors and metadata,
and the .pt's state dict loads strictly into a twin built from its config and knowledge bases
(every obj_*.safetensors of KB_DIR).

  /usr/bin/python3 tools/rag6d_twin/test_export.py --checkpoint CKPT --kb KB_DIR --work DIR
"""
import argparse
import json
import os
import subprocess
import sys

try:
    import numpy  # noqa: F401
    import torch
except ImportError as e:
    print(f"SKIP: the PyTorch twin needs torch and numpy ({e}); scripts/install-deps.sh installs them")
    sys.exit(77)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from rag6d_twin import files  # noqa: E402
from rag6d_twin.network import Rag6dTwin  # noqa: E402

import safetensors_io  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--kb", required=True, help="the knowledge bases of the checkpoint's objects")
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    pt, back = os.path.join(args.work, "model.pt"), os.path.join(args.work, "back.safetensors")
    export = os.path.join(HERE, "export.py")
    subprocess.run([sys.executable, export, "to-torch", args.checkpoint, pt], check=True)
    subprocess.run([sys.executable, export, "to-rag6d", pt, back], check=True)

    failures = []
    (a, meta_a), (b, meta_b) = safetensors_io.load_with_metadata(args.checkpoint), safetensors_io.load_with_metadata(back)
    if sorted(a) != sorted(b):
        failures.append(f"names differ: {sorted(set(a) ^ set(b))[:5]}")
    failures += [f"{k}: values or dtype differ" for k in a if k in b and
                 (a[k].dtype != b[k].dtype or not torch.equal(a[k], b[k]))]
    if meta_a != meta_b:
        failures.append(f"metadata differs: {sorted(k for k in set(meta_a) | set(meta_b) if meta_a.get(k) != meta_b.get(k))}")

    saved = torch.load(pt)
    config = json.loads(saved["metadata"]["config"])
    knowledge = {kb["obj_id"]: kb for kb in (files.load_knowledge_base(os.path.join(args.kb, name))
                                               for name in sorted(os.listdir(args.kb)))}
    model = Rag6dTwin(config, knowledge)
    model.load_state_dict(saved["state_dict"], strict=True)
    for f in failures:
        print("FAIL", f)
    print(f"export round trip of {len(a)} tensors:", "FAILED" if failures else "ok")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
