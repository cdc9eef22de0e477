#!/usr/bin/env python3
"""Depth error of pose estimates by how visible the object is.

  scripts/depth_by_visibility.py RESULTS.csv DATASET/SPLIT [--bins 0,0.5,0.8,0.95,1]

RESULTS.csv is a BOP results file (rag6d infer writes one); DATASET/SPLIT the split folder whose
scene_gt.json and scene_gt_info.json hold the ground truth (e.g. ../shared/data/lmo/test). In each
image, the estimates of an object are matched one to one to its GT instances, nearest translations
first.
Prints, per bin of visib_fract: the instances, the median ratio of estimated to true depth
(z_est / z_gt, > 1: too far) and the fraction within 5 % and 10 %. From an RGB crop the depth is the
least certain part of a pose, and MSSD's thresholds (5-50 % of the diameter) need it within a few %;
docs/results.md uses this to show where a depth bias comes from.
"""
import argparse
import csv
import json
import math
import os
import statistics
import sys


def read_estimates(path):
    estimates = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            try:
                key = (int(row["scene_id"]), int(row["im_id"]), int(row["obj_id"]))
                t = [float(x) for x in row["t"].split()]
            except (KeyError, ValueError) as e:
                sys.exit(f"{path}: not a BOP results file ({e})")
            if len(t) != 3:
                sys.exit(f"{path}: scene {key[0]} image {key[1]}: t has {len(t)} values, not 3")
            estimates.setdefault(key, []).append(t)
    return estimates


def ground_truth(split_dir):
    """-> [(scene_id, im_id, obj_id, t, visib_fract)]"""
    instances = []
    scenes = sorted(d for d in os.listdir(split_dir) if os.path.isfile(os.path.join(split_dir, d, "scene_gt.json")))
    if not scenes:
        sys.exit(f"{split_dir}: no scene folder with a scene_gt.json")
    for scene in scenes:
        folder = os.path.join(split_dir, scene)
        with open(os.path.join(folder, "scene_gt.json")) as f:
            gt = json.load(f)
        with open(os.path.join(folder, "scene_gt_info.json")) as f:
            info = json.load(f)
        for im, poses in gt.items():
            for g, i in zip(poses, info[im]):
                instances.append((int(scene), int(im), g["obj_id"], g["cam_t_m2c"], i["visib_fract"]))
    return instances


def matches(estimates, instances):
    """-> [(t, t_gt, visib_fract)]: per image and object, pairs nearest first, each used once."""
    groups = {}
    for scene, im, obj, t_gt, visib in instances:
        groups.setdefault((scene, im, obj), []).append((t_gt, visib))
    out = []
    for key, gts in groups.items():
        ests = estimates.get(key, [])
        pairs = sorted((math.dist(e, g[0]), i, j) for i, e in enumerate(ests) for j, g in enumerate(gts))
        used_e, used_g = set(), set()
        for _, i, j in pairs:
            if i not in used_e and j not in used_g:
                used_e.add(i)
                used_g.add(j)
                out.append((ests[i], gts[j][0], gts[j][1]))
    return out


def bin_of(visib, edges):
    """Index of the bin [edges[k], edges[k + 1]) holding visib, the last bin closed; None outside."""
    for k in range(len(edges) - 1):
        if edges[k] <= visib < edges[k + 1] or (k == len(edges) - 2 and visib == edges[-1]):
            return k
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results")
    parser.add_argument("split_dir")
    parser.add_argument("--bins", default="0,0.5,0.8,0.95,1", help="visib_fract bin edges")
    a = parser.parse_args()
    try:
        edges = [float(x) for x in a.bins.split(",")]
    except ValueError:
        sys.exit(f"--bins {a.bins}: not comma-separated numbers")
    if len(edges) < 2 or edges != sorted(edges):
        sys.exit(f"--bins {a.bins}: need at least two increasing edges")
    try:
        estimates = read_estimates(a.results)
        instances = ground_truth(a.split_dir)
    except OSError as e:
        sys.exit(f"{e.filename}: {e.strerror}")
    ratios = [[] for _ in edges[:-1]]
    for t, t_gt, visib in matches(estimates, instances):
        b = bin_of(visib, edges)
        if b is not None:
            ratios[b].append(t[2] / t_gt[2])
    print("visib_fract    instances  median z_est/z_gt  within 5 %  within 10 %")
    for k, r in enumerate(ratios):
        if not r:
            continue
        near = lambda x: sum(abs(v - 1) < x for v in r) / len(r)
        print(f"[{edges[k]:.2f}, {edges[k + 1]:.2f}]  {len(r):9d}  {statistics.median(r):17.3f}  "
              f"{near(0.05):10.2f}  {near(0.10):11.2f}")


if __name__ == "__main__":
    main()
