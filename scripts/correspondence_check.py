#!/usr/bin/env python3
"""How good a trained network's masks and correspondences are on chosen instances, real or rendered.

  scripts/correspondence_check.py --config RUN.json --checkpoint CKPT --out PANEL.png \\
      SPLIT_DIR:SCENE:IMAGE:OBJ [...]

For each instance (a BOP split folder such as ../shared/data/lmo/test or a `rag6d synth` test split,
a scene id, an image id and an object id with ground truth there) the script crops the image around
the instance's visible box as inference does (crop_scale x the longer side, resized to model.crop;
an axis-aligned crop rather than rag6d's crop camera, which is the same up to a few pixels' skew),
runs the network in the PyTorch twin (tools/rag6d_twin), and compares, pixel by pixel:
- the predicted mask (probability > 0.5) with the object's ground-truth projection (its CAD model's
  vertices at the GT pose, z-buffered; hidden parts included, so occluded objects score lower);
- each masked pixel's correspondence, the model vertex whose key matches its query best (the
  argmax the pose module samples from), with the model point seen there, in mm and in diameters.

Prints one line per instance and writes PANEL.png: per instance the crop, the mask probability, the
GT object coordinates and the predicted ones (coordinates as colours). The SurfEmb variant only: the
rag6d variant's frozen ViT is not in the checkpoint and a random one cannot be rebuilt outside rag6d.
Needs python3-torch and python3-numpy, python3-pil. docs/results.md (session 18) compares real and
synthetic LM-O instances with it.
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np
import torch
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from rag6d_twin import files  # noqa: E402
from rag6d_twin.network import Rag6dTwin  # noqa: E402

PLY_TYPES = {"char": "i1", "uchar": "u1", "short": "i2", "ushort": "u2", "int": "i4", "uint": "u4", "float": "f4",
             "double": "f8", "int8": "i1", "uint8": "u1", "int16": "i2", "uint16": "u2", "int32": "i4",
             "uint32": "u4", "float32": "f4", "float64": "f8"}


def read_ply_vertices(path):
    """(N, 3) vertex positions of a PLY mesh (ASCII or binary little-endian)."""
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline()
            if not line:
                sys.exit(f"{path}: no end_header line (not a PLY file)")
            header.append(line.decode("ascii", "replace").strip())
            if header[-1] == "end_header":
                break
        fmt = header[1].split()[1] if len(header) > 1 and header[1].startswith("format") else ""
        count, props, in_vertex = 0, [], False
        for line in header:
            words = line.split()
            if words[:2] == ["element", "vertex"]:
                count, in_vertex = int(words[2]), True
            elif words[:1] == ["element"]:
                in_vertex = False
            elif in_vertex and words[:1] == ["property"] and words[1] != "list":
                props.append((words[2], PLY_TYPES[words[1]]))
        names = [n for n, _ in props]
        if not {"x", "y", "z"} <= set(names):
            sys.exit(f"{path}: the vertices have no x, y, z properties")
        if fmt == "ascii":
            rows = np.array([f.readline().split()[:len(props)] for _ in range(count)], dtype=float)
            return rows[:, [names.index(a) for a in "xyz"]]
        if fmt != "binary_little_endian":
            sys.exit(f"{path}: PLY format '{fmt}' is not supported (ascii or binary_little_endian)")
        v = np.frombuffer(f.read(count * np.dtype([(n, "<" + t) for n, t in props]).itemsize),
                          np.dtype([(n, "<" + t) for n, t in props]), count)
        return np.stack([v["x"], v["y"], v["z"]], 1).astype(float)


def resolved_config(path, rag6d):
    done = subprocess.run([rag6d, "config", "--check", path], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{path}: rag6d config --check failed:\n{done.stderr}")
    return json.loads(done.stdout)


def bilinear(image, u, v):
    u0 = np.clip(np.floor(u).astype(int), 0, image.shape[1] - 2)
    v0 = np.clip(np.floor(v).astype(int), 0, image.shape[0] - 2)
    a, b = np.clip(u - u0, 0, 1)[..., None], np.clip(v - v0, 0, 1)[..., None]
    return (image[v0, u0] * (1 - a) * (1 - b) + image[v0, u0 + 1] * a * (1 - b) + image[v0 + 1, u0] * (1 - a) * b +
            image[v0 + 1, u0 + 1] * a * b)


def instance(spec):
    try:
        split_dir, scene, image, obj = spec.rsplit(":", 3)
        return split_dir, int(scene), int(image), int(obj)
    except ValueError:
        sys.exit(f"instance '{spec}': expected SPLIT_DIR:SCENE:IMAGE:OBJ")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", required=True, help="the run config the checkpoint was trained with")
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--out", required=True, help="the panel image (.png)")
    ap.add_argument("--rag6d", default=os.path.join(ROOT, "build", "apps", "rag6d"), help="rag6d binary")
    ap.add_argument("--vertices", type=int, default=20000, help="model vertices whose keys are matched")
    ap.add_argument("instances", nargs="+", metavar="SPLIT_DIR:SCENE:IMAGE:OBJ")
    a = ap.parse_args()
    torch.set_num_threads(1)
    config = resolved_config(a.config, a.rag6d)
    if config["model"]["variant"] != "surfemb":
        sys.exit(f"{a.config}: model.variant is '{config['model']['variant']}'; only the SurfEmb variant is supported")
    kb_dir = os.path.join(os.path.dirname(os.path.abspath(a.config)), config["kb"]["out"])
    models_dir = os.path.join(config["dataset"]["root"], config["dataset"]["models"])
    obj_ids = config["dataset"]["obj_ids"] or sorted(
        int(k) for k in json.load(open(os.path.join(models_dir, "models_info.json"))))
    twin = Rag6dTwin(config, {i: {} for i in obj_ids})
    state, _, _ = files.load_checkpoint(a.checkpoint)
    twin.load_state_dict(state)
    twin.eval()
    S, scale = config["model"]["crop"], config["dataset"]["crop_scale"]
    panels, rng = [], np.random.default_rng(0)
    print("instance | mask IoU | masked px / GT px | correspondence error median mm (diameters) | within 0.1 diameter")
    for spec in a.instances:
        split_dir, scene, im, obj = instance(spec)
        d = os.path.join(split_dir, f"{scene:06d}")
        gts = json.load(open(os.path.join(d, "scene_gt.json")))[str(im)]
        infos = json.load(open(os.path.join(d, "scene_gt_info.json")))[str(im)]
        K = np.array(json.load(open(os.path.join(d, "scene_camera.json")))[str(im)]["cam_K"]).reshape(3, 3)
        matches = [i for i, g in enumerate(gts) if g["obj_id"] == obj]
        if not matches:
            sys.exit(f"{spec}: object {obj} has no ground truth in image {im}")
        gt, info = gts[matches[0]], infos[matches[0]]
        names = [f for f in os.listdir(os.path.join(d, "rgb")) if f.split(".")[0] == f"{im:06d}"]
        if not names:
            sys.exit(f"{spec}: no rgb/{im:06d}.* in {d}")
        rgb = np.asarray(Image.open(os.path.join(d, "rgb", names[0])).convert("RGB")).astype(np.float32) / 255
        x, y, w, h = info["bbox_visib"]
        side = scale * max(w, h)
        x0, y0 = x + w / 2 - side / 2, y + h / 2 - side / 2
        grid = (np.arange(S) + 0.5) * side / S - 0.5
        us, vs = np.meshgrid(x0 + grid, y0 + grid)
        crop = bilinear(rgb, us, vs)

        x_in = torch.tensor(crop).permute(2, 0, 1)[None].float()
        if config["model"]["input_normalization"] == "per_crop":
            mean, std = x_in.mean((2, 3), keepdim=True), x_in.std((2, 3), unbiased=False, keepdim=True)
            x_in = (x_in - mean) / std.clamp_min(1e-2)
        else:
            x_in = (x_in - torch.tensor([0.485, 0.456, 0.406])[:, None, None]) / torch.tensor(
                [0.229, 0.224, 0.225])[:, None, None]
        kb = files.load_knowledge_base(os.path.join(kb_dir, f"obj_{obj:06d}.safetensors"))
        center, radius = np.array(kb["center"]), kb["radius"]
        xyz = read_ply_vertices(os.path.join(models_dir, f"obj_{obj:06d}.ply"))
        sample = xyz[rng.choice(len(xyz), min(a.vertices, len(xyz)), replace=False)]
        with torch.no_grad():
            queries, mask_logits, _ = twin(x_in, [obj])
            keys = twin.keys(obj, torch.tensor((sample - center) / radius).float())
            best = torch.einsum("ehw,ne->nhw", queries[0], keys).argmax(0).numpy()
        probability = torch.sigmoid(mask_logits)[0, 0].numpy()
        predicted = sample[best]

        R, t = np.array(gt["cam_R_m2c"]).reshape(3, 3), np.array(gt["cam_t_m2c"])
        cam = xyz @ R.T + t
        uv = cam @ K.T
        cu = np.floor((uv[:, 0] / uv[:, 2] - x0) * S / side).astype(int)
        cv = np.floor((uv[:, 1] / uv[:, 2] - y0) * S / side).astype(int)
        inside = np.where((cu >= 0) & (cu < S) & (cv >= 0) & (cv < S))[0]
        depth, seen = np.full((S, S), np.inf), np.full((S, S, 3), np.nan)
        for i in inside[np.argsort(-cam[inside, 2])]:  # far to near: the nearest vertex stays
            depth[cv[i], cu[i]] = cam[i, 2]
            seen[cv[i], cu[i]] = xyz[i]
        truth, masked = ~np.isnan(seen[..., 0]), probability > 0.5
        both = truth & masked
        error = np.linalg.norm(predicted - seen, axis=2)[both]
        diameter = 2 * radius
        iou = both.sum() / max(1, (truth | masked).sum())
        median = float(np.median(error)) if error.size else float("nan")
        within = float(np.mean(error < 0.1 * diameter)) if error.size else float("nan")
        print(f"{spec} | {iou:.2f} | {masked.sum()} / {truth.sum()} | {median:.0f} ({median / diameter:.2f}) | "
              f"{within:.2f}")
        lo, hi = xyz.min(0), xyz.max(0)
        colour = lambda p: np.nan_to_num((p - lo) / (hi - lo)) * 255  # noqa: E731
        panels.append(np.concatenate([crop * 255, np.repeat(probability[..., None] * 255, 3, 2),
                                      np.where(truth[..., None], colour(seen), 255),
                                      np.where(masked[..., None], colour(predicted), 255)], 1).astype(np.uint8))
    zoom = max(1, 192 // S)
    Image.fromarray(np.concatenate(panels, 0)).resize((4 * S * zoom, len(panels) * S * zoom), Image.NEAREST).save(a.out)


if __name__ == "__main__":
    main()
