"""tribo_sweep: a sweep stopped by SIGTERM and started again redoes nothing that finished and resumes the
interrupted run from its checkpoint; a run made to
fail is reported with its reason; a Slurm job array on a real one-node cluster (started here, on
loopback) gives the same sweep.csv as the same sweep run locally."""
import csv
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

from study_fixtures import BIN, ROOT, WorkDirTest, load_yaml

SWEEP = os.path.join(BIN, "tribo_sweep")


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


class ResumeTest(WorkDirTest):
    prefix = "sweep_test_"

    def setUp(self):
        super().setUp()
        self.out = os.path.join(self.dir, "sweep")

    def test_interrupted_sweep_started_again_redoes_nothing_that_finished(self):
        args = [SWEEP, "--bed-mass", "0.0003", "--set", "charging.relaxation_fraction=1e-7,2e-7,4e-7", "--seeds", "1",
                "--duration", "2", "--jobs", "1", "--out", self.out]
        sweep = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        deadline = time.time() + 300
        state = lambda r: (load_yaml_or_none(os.path.join(self.out, "runs", r, "status.yaml")) or {}).get("state")
        # stop it while the second run is under way (its tribo_run started), the first one done
        while time.time() < deadline and not (state("p00_s1") == "done" and state("p01_s1") == "running"):
            time.sleep(0.05)
        self.assertEqual((state("p00_s1"), state("p01_s1")), ("done", "running"), "no such moment within 300 s")
        time.sleep(0.3)
        sweep.send_signal(signal.SIGTERM)
        output, _ = sweep.communicate(timeout=120)
        self.assertEqual(sweep.returncode, 130, output)
        states = {r: state(r) for r in ("p00_s1", "p01_s1", "p02_s1")}
        self.assertEqual(states, {"p00_s1": "done", "p01_s1": "interrupted", "p02_s1": None})
        interrupted_run = os.path.join(self.out, "runs", "p01_s1")
        self.assertTrue(os.path.isfile(os.path.join(interrupted_run, "checkpoint")), "no checkpoint at SIGTERM")
        finished = [r for r, s in states.items() if s == "done"]
        stamps = {r: os.stat(os.path.join(self.out, "runs", r, "run.bag")).st_mtime_ns for r in finished}

        again = subprocess.run(args, capture_output=True, text=True, timeout=600)
        self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
        self.assertIn("%d done before, %d to run" % (len(finished), 3 - len(finished)), again.stdout)
        for r in finished:
            self.assertEqual(os.stat(os.path.join(self.out, "runs", r, "run.bag")).st_mtime_ns, stamps[r],
                             "%s was run again" % r)
        # the interrupted run went on from its checkpoint into a second bag, not from zero
        self.assertTrue(os.path.isfile(os.path.join(interrupted_run, "run_2.bag")), os.listdir(interrupted_run))
        with open(os.path.join(interrupted_run, "run.log")) as log:
            self.assertIn("resumed at t =", log.read())
        table = rows(os.path.join(self.out, "sweep.csv"))
        self.assertEqual([r["status"] for r in table if r["kind"] == "run"], ["done"] * 3)
        self.assertEqual(len([r for r in table if r["kind"] == "point"]), 3)

    def test_a_failed_run_is_reported_with_its_reason(self):
        # 5 mm is beyond the shaker's envelope (3 mm): tribo_run refuses that point's configuration
        result = subprocess.run([SWEEP, "--bed-mass", "0.0003", "--set", "shaker.amplitude=0.001,0.005", "--seeds", "1",
                                 "--duration", "0.5", "--out", self.out], capture_output=True, text=True, timeout=600)
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        self.assertIn("p01_s1 failed", result.stderr)
        self.assertIn("amplitude", result.stderr)
        table = {(r["kind"], r["point"]): r for r in rows(os.path.join(self.out, "sweep.csv"))}
        self.assertEqual(table[("run", "p00")]["status"], "done")
        self.assertEqual(table[("run", "p01")]["status"], "failed")
        self.assertIn("amplitude", table[("run", "p01")]["reason"])
        self.assertEqual(table[("point", "p01")]["status"], "0 of 1 runs done")
        # started again, the failed run is the one run again
        again = subprocess.run([SWEEP, "--bed-mass", "0.0003", "--set", "shaker.amplitude=0.001,0.005", "--seeds",
                                "1", "--duration", "0.5", "--out", self.out], capture_output=True, text=True, timeout=600)
        self.assertIn("1 done before, 1 to run", again.stdout)

    def test_another_sweep_in_the_same_directory_is_refused(self):
        first = subprocess.run([SWEEP, "--bed-mass", "0.0003", "--seeds", "1", "--duration", "0.2", "--out", self.out],
                               capture_output=True, text=True, timeout=600)
        self.assertEqual(first.returncode, 0, first.stderr)
        second = subprocess.run([SWEEP, "--bed-mass", "0.0004", "--seeds", "1", "--duration", "0.2", "--out", self.out],
                                capture_output=True, text=True, timeout=600)
        self.assertEqual(second.returncode, 1)
        self.assertIn("holds another sweep", second.stderr)


def load_yaml_or_none(path):
    try:
        return load_yaml(path)
    except Exception:  # not there yet, or caught mid-write
        return None


class SlurmTest(unittest.TestCase):
    """A real Slurm (slurmctld, slurmd, munge) on loopback: the test fails if it cannot start."""

    def test_job_array_gives_the_same_sweep_csv_as_the_local_sweep(self):
        work = tempfile.mkdtemp(prefix="slurm_test_")
        cluster = os.path.join(work, "cluster")
        script = os.path.join(ROOT, "scripts", "slurm_cluster")
        started = subprocess.run([script, "start", cluster], capture_output=True, text=True, timeout=180)
        try:
            self.assertEqual(started.returncode, 0, "the test's Slurm cluster did not start:\n" + started.stderr)
            line = started.stdout.strip()
            self.assertTrue(line.startswith("export SLURM_CONF="), line)
            env = dict(os.environ, SLURM_CONF=line.split("=", 1)[1])
            args = ["--bed-mass", "0.0003", "--seeds", "3", "--duration", "0.5"]
            on_slurm = subprocess.run([SWEEP] + args + ["--slurm", "--out", os.path.join(work, "slurm")], env=env,
                                      capture_output=True, text=True, timeout=900)
            self.assertEqual(on_slurm.returncode, 0, on_slurm.stdout + on_slurm.stderr)
            self.assertIn("submitted Slurm job array", on_slurm.stdout)
            self.assertEqual(len([n for n in os.listdir(os.path.join(work, "slurm", "slurm")) if n.endswith(".log")]), 3)
            local = subprocess.run([SWEEP] + args + ["--out", os.path.join(work, "local")], capture_output=True,
                                   text=True, timeout=900)
            self.assertEqual(local.returncode, 0, local.stderr)
            with open(os.path.join(work, "slurm", "sweep.csv")) as a, open(os.path.join(work, "local", "sweep.csv")) as b:
                slurm_table, local_table = a.read(), b.read()
            self.assertEqual(slurm_table, local_table)
            self.assertEqual(slurm_table.count("\nrun,"), 3)
        finally:
            subprocess.run([script, "stop", cluster], capture_output=True, timeout=120)
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
