#!/usr/bin/python3
"""The twin's state dict (names, order, shapes) against rag6d's pinned snapshots
(tests/models/snapshots/<config>.txt, two objects) for tiny, cpu and paper (ctest
twin_state_dict_snapshots); the configs are resolved by `rag6d config --check`.

  /usr/bin/python3 tools/rag6d_twin/test_snapshots.py --rag6d build/apps/rag6d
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
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.dirname(HERE))
from rag6d_twin.network import Rag6dTwin  # noqa: E402


def random_knowledge(points, width):
    return {i: {"points": torch.rand(points, 3), "colors": torch.rand(points, 3),
                "features": torch.rand(points, width)} for i in (1, 2)}


def listing(model):
    return "".join(f"{k} [{', '.join(str(s) for s in t.shape)}]\n" for k, t in model.state_dict().items())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rag6d", required=True, help="build/apps/rag6d")
    args = ap.parse_args()
    failures = 0
    for name in ("tiny", "cpu", "paper"):
        config = json.loads(subprocess.run([args.rag6d, "config", "--check", os.path.join(ROOT, "configs", name + ".json")],
                                           check=True, capture_output=True, text=True).stdout)
        with torch.no_grad():
            model = Rag6dTwin(config, random_knowledge(config["kb"]["points"], config["model"]["vit"]["embed_dim"]))
        with open(os.path.join(ROOT, "tests", "models", "snapshots", name + ".txt")) as f:
            expected = f.read()
        ours = listing(model)
        if ours != expected:
            failures += 1
            diff = [(a, b) for a, b in zip(ours.splitlines(), expected.splitlines()) if a != b]
            print(f"FAIL {name}: the twin's state dict differs from the snapshot; first difference: "
                  f"{diff[0] if diff else 'in length'}")
        else:
            print(f"{name}: {len(model.state_dict())} entries as the snapshot")
        del model
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
