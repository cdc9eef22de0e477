"""A PyTorch twin of the rag6d network (docs/pytorch-twin.md): the same modules, parameter names,
losses and Adam step, reading and writing rag6d's checkpoints and knowledge bases."""
import os
import sys

# The shared helpers of tools/ (safetensors_io, dinov2_reference) are top-level modules there.
_TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _TOOLS not in sys.path:
    sys.path.insert(0, _TOOLS)
