"""rag6d's files in PyTorch: training checkpoints (train/checkpoint.h: "model.<name>" tensors,
"optimizer.<key>" tensors, metadata format/step/loss/config/rng) and knowledge bases
(models/knowledge_base.h: points, normals, colors, features; metadata format, obj_id,
bounding_sphere_mm, encoder, views_seen_min). rag6d reads float tensors only: integer tensors
(BatchNorm's num_batches_tracked) are written as float32.
"""
import os

import torch

import safetensors_io

CHECKPOINT_FORMAT = "rag6d-checkpoint-1"
KNOWLEDGE_BASE_FORMAT = "rag6d-knowledge-base-1"


def load_checkpoint(path):
    """-> (model state {name: tensor}, optimizer state {key: tensor}, metadata {key: str})."""
    tensors, meta = safetensors_io.load_with_metadata(path)
    if meta.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{path}: not a rag6d checkpoint (no '{CHECKPOINT_FORMAT}' format metadata)")
    model = {k[len("model."):]: t for k, t in tensors.items() if k.startswith("model.")}
    optimizer = {k[len("optimizer."):]: t for k, t in tensors.items() if k.startswith("optimizer.")}
    return model, optimizer, meta


def save_checkpoint(path, model_state, optimizer_state, metadata):
    """Writes a checkpoint rag6d loads (metadata needs step, loss, config and rng)."""
    missing = [k for k in ("step", "loss", "config", "rng") if k not in metadata]
    if missing:
        raise ValueError(f"{path}: checkpoint metadata lacks {', '.join(missing)}")
    tensors = {"model." + k: _float(t) for k, t in model_state.items()}
    tensors.update({"optimizer." + k: _float(t) for k, t in (optimizer_state or {}).items()})
    safetensors_io.save(tensors, path, dict(metadata, format=CHECKPOINT_FORMAT))


def _float(t):
    return t if t.is_floating_point() else t.to(torch.float32)


def load_knowledge_base(path):
    """-> {points, normals, colors, features, obj_id, center (3), radius, encoder, views_seen_min}."""
    tensors, meta = safetensors_io.load_with_metadata(path)
    if meta.get("format") != KNOWLEDGE_BASE_FORMAT:
        raise ValueError(f"{path}: not a rag6d knowledge base (format metadata is '{meta.get('format', '')}')")
    for key in ("points", "normals", "colors", "features"):
        if key not in tensors:
            raise ValueError(f"{path}: not a rag6d knowledge base (missing tensor '{key}')")
    n = tensors["points"].shape[0]
    for key in ("points", "normals", "colors"):
        if tuple(tensors[key].shape) != (n, 3):
            raise ValueError(f"{path}: {key} is {tuple(tensors[key].shape)}, expected ({n}, 3)")
    if tensors["features"].dim() != 2 or tensors["features"].shape[0] != n:
        raise ValueError(f"{path}: features must be ({n}, D), got {tuple(tensors['features'].shape)}")
    *center, radius = (float(v) for v in meta["bounding_sphere_mm"].split())
    kb = {k: tensors[k] for k in ("points", "normals", "colors", "features")}
    kb.update(obj_id=int(meta["obj_id"]), center=center, radius=radius, encoder=meta.get("encoder", ""),
              views_seen_min=int(meta.get("views_seen_min", 0)))
    return kb


def save_knowledge_base(path, kb):
    meta = {"format": KNOWLEDGE_BASE_FORMAT, "obj_id": str(kb["obj_id"]),
            "bounding_sphere_mm": " ".join(repr(float(v)) for v in list(kb["center"]) + [kb["radius"]]),
            "encoder": kb.get("encoder", ""), "views_seen_min": str(kb.get("views_seen_min", 0))}
    safetensors_io.save({k: kb[k] for k in ("points", "normals", "colors", "features")}, path, meta)


def knowledge_base_path(directory, obj_id):
    return os.path.join(directory, f"obj_{obj_id:06d}.safetensors")


def load_knowledge_bases(directory, obj_ids):
    return {i: load_knowledge_base(knowledge_base_path(directory, i)) for i in obj_ids}


def load_state(model, state, path="state dict"):
    """Strict load of rag6d names into a twin (or any module); errors list missing/unexpected keys."""
    ours = model.state_dict()
    missing, unexpected = sorted(set(ours) - set(state)), sorted(set(state) - set(ours))
    shapes = [f"{k} {tuple(state[k].shape)} vs {tuple(ours[k].shape)}" for k in ours
              if k in state and tuple(state[k].shape) != tuple(ours[k].shape)]
    if missing or unexpected or shapes:
        raise ValueError(f"{path}: does not fit the model: missing {missing}, unexpected {unexpected}, "
                         f"shapes {shapes}")
    model.load_state_dict({k: state[k].to(ours[k].dtype) for k in ours})
