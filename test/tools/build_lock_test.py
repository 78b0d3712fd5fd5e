"""scripts/common.sh's tribo_build builds a tree one script at a time: two started together (a test run beside
a bench) each build in turn, the second saying it waits, and both succeed. Checked on a probe tree: a copy of
common.sh beside a CMakeLists.txt whose one target writes when it starts and ends, and takes a second."""
import os
import shutil
import subprocess
import tempfile
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

PROBE = r"""cmake_minimum_required(VERSION 3.10)
project(build_lock_probe NONE)
add_custom_target(probe ALL COMMAND sh -c "echo start $(date +%s.%N) >> ${CMAKE_SOURCE_DIR}/intervals; sleep 1; echo end $(date +%s.%N) >> ${CMAKE_SOURCE_DIR}/intervals" VERBATIM)
"""


class BuildLockTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="build_lock_test_")
        os.mkdir(os.path.join(self.dir, "scripts"))
        shutil.copy(os.path.join(ROOT, "scripts", "common.sh"), os.path.join(self.dir, "scripts"))
        with open(os.path.join(self.dir, "CMakeLists.txt"), "w") as f:
            f.write(PROBE)

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def build(self):
        return subprocess.Popen(["bash", "-c", 'source scripts/common.sh; tribo_build'], cwd=self.dir,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def test_two_builds_started_together_run_one_after_the_other(self):
        first = self.build()
        second = self.build()
        outputs = [p.communicate(timeout=120) for p in (first, second)]
        self.assertEqual([first.returncode, second.returncode], [0, 0], outputs)
        with open(os.path.join(self.dir, "intervals")) as f:
            events = [line.split() for line in f]
        self.assertEqual([e[0] for e in events], ["start", "end", "start", "end"], events)
        self.assertLessEqual(float(events[1][1]), float(events[2][1]))
        waited = [err for _, err in outputs if "another build of" in err and "waiting for it" in err]
        self.assertEqual(len(waited), 1, outputs)


if __name__ == "__main__":
    unittest.main()
