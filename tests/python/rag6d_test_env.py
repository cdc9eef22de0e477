"""What the Python tests share: the paths ctest passes (tests/CMakeLists.txt) and running the rag6d program."""
import os
import shutil
import subprocess
import tempfile
import unittest

RAG6D_EXE = os.environ["RAG6D_EXE"]
SOURCE_DIR = os.environ["RAG6D_SOURCE_DIR"]
SHARED_DATA = os.environ.get("RAG6D_SHARED_DATA", "")
LMO = os.path.join(SHARED_DATA, "lmo")
CNOS_MEGAPOSE = os.path.join(SHARED_DATA, "bop_results",
                             "cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv")


def require_shared_data(test):
    """Skips the test, saying why, when the shared LM-O data is absent."""
    if not os.path.isfile(CNOS_MEGAPOSE):
        raise unittest.SkipTest(f"the shared LM-O data is absent ({CNOS_MEGAPOSE}): "
                                "set RAG6D_SHARED_DATA to the folder with lmo/ and bop_results/")


def run_rag6d(*args):
    """Runs the rag6d program (one thread, quiet); fails the test with its output when it fails."""
    r = subprocess.run([RAG6D_EXE, "--threads", "1", "--quiet", *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"rag6d {' '.join(map(str, args))} failed:\n{r.stdout}{r.stderr}")
    return r.stdout


class TempDirTest(unittest.TestCase):
    """A fresh temporary folder per test, removed afterwards."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="rag6d_pytest_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def path(self, *parts):
        return os.path.join(self.dir, *parts)
