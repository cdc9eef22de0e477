"""scripts/depth_by_visibility.py on a hand-made split: the bins, the matching and the bad input."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.environ.get("RAG6D_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                      "scripts", "depth_by_visibility.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


class DepthByVisibility(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        root = self.dir.name
        self.split = os.path.join(root, "test")
        scene = os.path.join(self.split, "000002")
        os.makedirs(scene)
        R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
        # Image 0: two instances of object 1 (one hidden, one whole) and object 5 half visible.
        gt = {"0": [{"obj_id": 1, "cam_R_m2c": R, "cam_t_m2c": [0, 0, 1000]},
                    {"obj_id": 1, "cam_R_m2c": R, "cam_t_m2c": [200, 0, 800]},
                    {"obj_id": 5, "cam_R_m2c": R, "cam_t_m2c": [0, 100, 500]}]}
        info = {"0": [{"visib_fract": 0.3}, {"visib_fract": 1.0}, {"visib_fract": 0.6}]}
        json.dump(gt, open(os.path.join(scene, "scene_gt.json"), "w"))
        json.dump(info, open(os.path.join(scene, "scene_gt_info.json"), "w"))
        self.csv = os.path.join(root, "m_lmo-test.csv")
        rows = ["scene_id,im_id,obj_id,score,R,t,time",
                # listed out of order: matched by the nearest translation, not by order
                "2,0,1,1,1 0 0 0 1 0 0 0 1,200 0 840,1",   # the whole one, 5 % far
                "2,0,1,1,1 0 0 0 1 0 0 0 1,0 0 1500,1",    # the hidden one, 50 % far
                "2,0,5,1,1 0 0 0 1 0 0 0 1,0 100 490,1"]   # 2 % near
        open(self.csv, "w").write("\n".join(rows) + "\n")

    def tearDown(self):
        self.dir.cleanup()

    def test_bins_hold_each_instance_with_its_ratio(self):
        r = run(self.csv, self.split, "--bins", "0,0.5,0.8,1")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = {l.split("]")[0] + "]": l.split("]")[1].split() for l in r.stdout.splitlines()[1:]}
        self.assertEqual(lines["[0.00, 0.50]"][:2], ["1", "1.500"])
        self.assertEqual(lines["[0.50, 0.80]"][:2], ["1", "0.980"])
        self.assertEqual(lines["[0.80, 1.00]"][:2], ["1", "1.050"])  # visib_fract 1.0 is in the closed last bin
        self.assertEqual(lines["[0.50, 0.80]"][2:], ["1.00", "1.00"])  # within 5 % and 10 %
        self.assertEqual(lines["[0.80, 1.00]"][2:], ["0.00", "1.00"])  # 1.050: not within 5 %

    def test_bad_input_gives_one_clear_error(self):
        missing = run(os.path.join(self.dir.name, "none.csv"), self.split)
        self.assertNotEqual(missing.returncode, 0)
        self.assertIn("none.csv: No such file or directory", missing.stderr)
        no_scenes = run(self.csv, self.dir.name)
        self.assertNotEqual(no_scenes.returncode, 0)
        self.assertIn("no scene folder with a scene_gt.json", no_scenes.stderr)
        bad_bins = run(self.csv, self.split, "--bins", "0.8,0.5")
        self.assertNotEqual(bad_bins.returncode, 0)
        self.assertIn("--bins 0.8,0.5: need at least two increasing edges", bad_bins.stderr)
        open(self.csv, "w").write("a,b\n1,2\n")
        not_bop = run(self.csv, self.split)
        self.assertNotEqual(not_bop.returncode, 0)
        self.assertIn("not a BOP results file", not_bop.stderr)
        for r in (missing, no_scenes, bad_bins, not_bop):
            self.assertNotIn("Traceback", r.stderr)


if __name__ == "__main__":
    unittest.main()
