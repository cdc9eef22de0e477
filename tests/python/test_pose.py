"""rag6d.PoseEstimator: on the same boxes, the poses `rag6d infer` writes, from a numpy RGB image."""
import json
import os
import shutil
import tempfile
import unittest

import numpy as np

import rag6d
from rag6d_test_env import SOURCE_DIR, run_rag6d


class PoseEstimation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="rag6d_pytest_pose_")
        data = os.path.join(cls.dir, "data")
        run_rag6d("objects", "--out", data, "--resolution", "6")
        for split, images in (("train", 2), ("test", 1)):
            run_rag6d("synth", "--models", f"{data}/models", "--out", data, "--split", split, "--scenes", 1,
                      "--images", images, "--width", 96, "--height", 72, "--objects-per-image", 2)
        with open(os.path.join(SOURCE_DIR, "configs", "tiny.json")) as f:
            config = json.load(f)
        config["model"]["variant"] = "surfemb"  # needs no knowledge base
        config["dataset"] = {"root": "data", "min_px_count_visib": 50}
        config["train"] = {"out": "run", "batch": 2, "steps": 1, "n_pos": 32, "n_neg": 32, "workers": 1}
        config["infer"] = {"hypotheses": 50, "scored": 10, "surface_points": 200}
        cls.config = os.path.join(cls.dir, "run.json")
        with open(cls.config, "w") as f:
            json.dump(config, f)
        run_rag6d("train", "--config", cls.config)
        cls.checkpoint = os.path.join(cls.dir, "run", "checkpoint.safetensors")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def path(self, *parts):
        return os.path.join(self.dir, *parts)

    def test_poses_equal_rag6d_infer_with_the_gt_boxes(self):
        csv = self.path("tiny_builtin-test.csv")
        run_rag6d("infer", "--config", self.config, "--checkpoint", self.checkpoint, "--out", csv)
        expected = rag6d.bop.read_results(csv)
        self.assertGreater(len(expected["obj_id"]), 0)

        scene = self.path("data", "test", "000000")
        K = rag6d.bop.read_scene_camera(os.path.join(scene, "scene_camera.json"))[0]["cam_K"]
        gt = rag6d.bop.read_scene_gt(os.path.join(scene, "scene_gt.json"))[0]
        info = rag6d.bop.read_scene_gt_info(os.path.join(scene, "scene_gt_info.json"))[0]
        # The boxes `rag6d infer` takes: per target, the visible GT boxes of its object, at most
        # inst_count; a BOP bbox_visib [x, y, w, h] spans w + 1 pixels, a detection box w.
        boxes, obj_ids = [], []
        for target in rag6d.bop.read_targets(self.path("data", "test_targets_bop19.json")):
            visible = [i for i, g in enumerate(gt) if g["obj_id"] == target["obj_id"] and info[i]["bbox_visib"][2] > 0]
            for i in visible[:target["inst_count"]]:
                boxes.append(np.add(info[i]["bbox_visib"], [0, 0, 1, 1]))
                obj_ids.append(target["obj_id"])
        (rgb_file,) = os.listdir(os.path.join(scene, "rgb"))
        image = rag6d.bop.read_rgb(os.path.join(scene, "rgb", rgb_file))
        estimator = rag6d.PoseEstimator(self.config, self.checkpoint)
        poses = [p for p in estimator.estimate(image, K, np.array(boxes, dtype=float), obj_ids) if p["found"]]
        self.assertEqual([p["obj_id"] for p in poses], list(expected["obj_id"]))
        for row, p in enumerate(poses):
            np.testing.assert_allclose(p["R"], expected["R"][row], atol=1e-9)
            np.testing.assert_allclose(p["t"], expected["t"][row], atol=1e-6)
            self.assertAlmostEqual(p["score"], expected["score"][row], places=9)

    def test_bad_input_raises_with_the_message(self):
        estimator = rag6d.PoseEstimator(self.config, self.checkpoint)
        image = np.zeros((72, 96, 3), dtype=np.uint8)
        with self.assertRaisesRegex(ValueError, "obj_id 99 is not an object of this run"):
            estimator.estimate(image, np.eye(3), np.array([[1.0, 1, 20, 20]]), [99])
        with self.assertRaisesRegex(ValueError, r"image: expected an \(H, W, 3\) uint8 RGB array"):
            estimator.estimate(np.zeros((72, 96)), np.eye(3), np.array([[1.0, 1, 20, 20]]), [1])
        with self.assertRaisesRegex(RuntimeError, "no_such.safetensors"):
            rag6d.PoseEstimator(self.config, self.path("no_such.safetensors"))


if __name__ == "__main__":
    unittest.main()
