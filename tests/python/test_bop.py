"""rag6d.bop: the evaluation gives `rag6d eval`'s scores dict, on a CSV or on arrays; BOP files read and write."""
import json
import os
import unittest

import numpy as np

import rag6d
from rag6d_test_env import CNOS_MEGAPOSE, LMO, TempDirTest, require_shared_data, run_rag6d


class EvaluateLmo(TempDirTest):
    def test_cnos_megapose_scores_equal_rag6d_eval_on_the_csv_and_on_arrays(self):
        require_shared_data(self)
        scores = rag6d.bop.evaluate(LMO, "test", CNOS_MEGAPOSE, errors="mssd,mspd")
        self.assertEqual(scores["bop19_average_recall_mssd"], 0.49411764705882344)
        self.assertEqual(scores["bop19_average_recall_mspd"], 0.6067128027681661)
        out = self.path("scores.json")
        run_rag6d("eval", "--dataset", LMO, "--split", "test", "--results", CNOS_MEGAPOSE, "--errors", "mssd,mspd",
                  "--out", out)
        with open(out) as f:
            cli = json.load(f)
        self.assertEqual(scores, cli)
        self.assertEqual(list(scores), list(cli))  # the same key order too
        arrays = rag6d.bop.read_results(CNOS_MEGAPOSE)
        self.assertEqual(rag6d.bop.evaluate(LMO, "test", arrays, errors=["mssd", "mspd"]), cli)


class EvaluateErrors(TempDirTest):
    def test_errors_arrive_as_exceptions_with_the_libraries_messages(self):
        with self.assertRaisesRegex(RuntimeError, "no_such_dataset"):
            rag6d.bop.evaluate(self.path("no_such_dataset"), "test", self.path("r.csv"))
        with self.assertRaisesRegex(ValueError, "unknown"):
            rag6d.bop.evaluate(self.dir, "test", self.path("r.csv"), errors="mssd,add")
        bad = {"scene_id": [2], "im_id": [3], "obj_id": [1], "score": [1.0], "R": np.eye(3).reshape(1, 9),
               "t": np.zeros((1, 3))}
        with self.assertRaisesRegex(ValueError, r"results\['R'\]: expected shape \(1, 3, 3\), got \(1, 9\)"):
            rag6d.bop.write_results(self.path("r_x-test.csv"), bad)


class Files(TempDirTest):
    def test_results_round_trip_through_the_csv(self):
        rng = np.random.default_rng(0)
        results = {"scene_id": np.array([1, 1, 2]), "im_id": np.array([4, 4, 0]), "obj_id": np.array([5, 6, 5]),
                   "score": rng.random(3), "R": rng.standard_normal((3, 3, 3)), "t": rng.standard_normal((3, 3)),
                   "time": np.array([0.5, 0.5, -1.0])}
        path = self.path("m_ds-test.csv")
        rag6d.bop.write_results(path, results)
        back = rag6d.bop.read_results(path)
        self.assertEqual(sorted(back), sorted(results))
        for key, value in results.items():
            np.testing.assert_array_equal(back[key], value, err_msg=key)
        with open(path) as f:
            self.assertEqual(f.readline().strip(), "scene_id,im_id,obj_id,score,R,t,time")

    def test_scene_files_and_targets_round_trip(self):
        K = np.array([[572.4, 0, 325.3], [0, 573.6, 242.0], [0, 0, 1]])
        R = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], dtype=float)
        rag6d.bop.write_scene_camera(self.path("scene_camera.json"), {3: {"cam_K": K, "depth_scale": 0.1}})
        camera = rag6d.bop.read_scene_camera(self.path("scene_camera.json"))
        np.testing.assert_array_equal(camera[3]["cam_K"], K)
        self.assertEqual(camera[3]["depth_scale"], 0.1)
        gt = {3: [{"obj_id": 5, "cam_R_m2c": R, "cam_t_m2c": np.array([1.5, -2, 900])}]}
        rag6d.bop.write_scene_gt(self.path("scene_gt.json"), gt)
        back = rag6d.bop.read_scene_gt(self.path("scene_gt.json"))
        self.assertEqual(back[3][0]["obj_id"], 5)
        np.testing.assert_array_equal(back[3][0]["cam_R_m2c"], R)
        np.testing.assert_array_equal(back[3][0]["cam_t_m2c"], [1.5, -2, 900])
        targets = [{"scene_id": 2, "im_id": 3, "obj_id": 5, "inst_count": 1}]
        rag6d.bop.write_targets(self.path("targets.json"), targets)
        self.assertEqual(rag6d.bop.read_targets(self.path("targets.json")), targets)

    def test_shared_lmo_files_read(self):
        require_shared_data(self)
        info = rag6d.bop.read_models_info(os.path.join(LMO, "models", "models_info.json"))
        self.assertEqual(sorted(info), [1, 5, 6, 8, 9, 10, 11, 12])
        self.assertEqual(len(rag6d.bop.read_targets(os.path.join(LMO, "test_targets_bop19.json"))), 1445)
        gt_info = rag6d.bop.read_scene_gt_info(os.path.join(LMO, "test", "000002", "scene_gt_info.json"))
        self.assertEqual(len(gt_info), 200)


if __name__ == "__main__":
    unittest.main()
