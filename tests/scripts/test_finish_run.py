"""scripts/finish_run.py on a hand-made run folder: the schedule it writes, the step rate it reads and
the bad input."""
import json
import os
import struct
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.environ.get("RAG6D_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                      "scripts", "finish_run.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)


def write_checkpoint(path, step):
    header = json.dumps({"__metadata__": {"format": "rag6d-checkpoint-1", "step": str(step)}}).encode()
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(header)) + header)


def write_log(path, stretches):
    """stretches: [(first step, last step, seconds)], each a resumed process's run."""
    with open(path, "w") as f:
        for first, last, seconds in stretches:
            f.write(json.dumps({"data": "train", "instances": 10}) + "\n")
            for i in range(11):
                f.write(json.dumps({"step": first + (last - first) * i // 10, "seconds": seconds * i / 10,
                                    "loss": 1.0}) + "\n")


class FinishRun(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        root = self.dir.name
        self.config = os.path.join(root, "surfemb.json")
        with open(self.config, "w") as f:
            json.dump({"dataset": {"root": "data"}, "train": {"out": "run", "lr": 0.0003, "steps": 100000}}, f)
        self.run_dir = os.path.join(root, "run")
        os.makedirs(self.run_dir)
        write_checkpoint(os.path.join(self.run_dir, "checkpoint.safetensors"), 1000)
        # 2 steps/s, then 2.5 steps/s in the last stretch.
        self.log = os.path.join(self.run_dir, "log.jsonl")
        write_log(self.log, [(0, 500, 250), (500, 1000, 200)])

    def tearDown(self):
        self.dir.cleanup()

    def finished(self):
        with open(os.path.join(self.dir.name, "surfemb_finish.json")) as f:
            return json.load(f)

    def test_decays_over_the_steps_the_recent_rate_makes_in_the_time(self):
        r = run(self.config, "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        c = self.finished()
        self.assertEqual(c["train"]["decay_steps"], 1425)  # 2.5 steps/s x 600 s x 0.95
        self.assertEqual(c["train"]["steps"], 1000 + 1425)
        self.assertEqual(c["train"]["lr"], 0.0003)  # the rest as it was
        self.assertEqual(c["dataset"], {"root": "data"})
        self.assertIn("--resume --minutes 10", r.stdout)

    def test_a_short_last_stretch_takes_the_rate_of_the_one_before(self):
        write_log(self.log, [(0, 500, 250), (500, 1000, 200), (1000, 1010, 30)])
        r = run(self.config, "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(self.finished()["train"]["decay_steps"], 1425)

    def test_a_slowed_last_stretch_takes_the_faster_rate_before_it(self):
        # 2.5 steps/s, then 1 step/s (a benchmark beside it), then one too short to count.
        write_log(self.log, [(0, 500, 200), (500, 600, 100), (600, 605, 20)])
        r = run(self.config, "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(self.finished()["train"]["decay_steps"], 1425)
        # Only the last three stretches of a minute or more count: an old fast one does not.
        write_log(self.log, [(0, 1000, 200), (1000, 1100, 100), (1100, 1200, 100), (1200, 1300, 100)])
        r = run(self.config, "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(self.finished()["train"]["decay_steps"], 570)  # 1 step/s x 600 s x 0.95

    def test_steps_given_directly(self):
        r = run(self.config, "10", "--steps", "300")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual((self.finished()["train"]["steps"], self.finished()["train"]["decay_steps"]), (1300, 300))

    def test_bad_input_gives_one_clear_error_and_no_file(self):
        out = os.path.join(self.dir.name, "surfemb_finish.json")
        write_log(self.log, [(0, 100, 30)])
        short = run(self.config, "10")
        self.assertNotEqual(short.returncode, 0)
        self.assertIn("no logged stretch of 60 s or more", short.stderr)
        self.assertFalse(os.path.exists(out))
        os.remove(os.path.join(self.run_dir, "checkpoint.safetensors"))
        missing = run(self.config, "10", "--steps", "5")
        self.assertNotEqual(missing.returncode, 0)
        self.assertIn("checkpoint.safetensors: No such file or directory", missing.stderr)
        self.assertNotEqual(run(self.config, "0").returncode, 0)
        elsewhere = run(self.config, "10", "--steps", "5", "--out", os.path.join(tempfile.gettempdir(), "x.json"))
        self.assertNotEqual(elsewhere.returncode, 0)
        no_config = run(os.path.join(self.dir.name, "none.json"), "10")
        self.assertIn("none.json: No such file or directory", no_config.stderr)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
