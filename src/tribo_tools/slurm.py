"""The sweep's runs as one Slurm job array: Slurm is the engine, nothing here schedules.

Each array task runs one pending run (`tribo_sweep --run-task DIR TASKS`, line SLURM_ARRAY_TASK_ID
of TASKS names it) exactly as a local worker would, so the same seeds give the same numbers. The
sweep directory must be on a file system the compute nodes share, at the same path. There may be no
accounting daemon: a task's outcome is its run's status.yaml, and a task that left none (killed at its
time limit, say) is reported failed with its Slurm log named.
"""
import os
import shutil
import subprocess
import sys
import time

import yaml

from tribo_tools import UserError
from tribo_tools.rig import executable

POLL_SECONDS = 3.0
FINAL = ("done", "failed", "interrupted")


class SlurmOptions:
    def __init__(self, partition=None, time_limit=None, wait=True):
        self.partition, self.time_limit, self.wait = partition, time_limit, wait


def _command(name):
    path = shutil.which(name)
    if not path:
        raise UserError("--slurm needs Slurm's %s on PATH (Debian: slurm-client); none found" % name)
    return path


def _queued(job_id):
    """True while any task of the job is pending or running."""
    result = subprocess.run([_command("squeue"), "-h", "-j", str(job_id), "-o", "%i"], capture_output=True,
                            text=True)
    if result.returncode != 0:
        # squeue says "Invalid job id" once the job has left the controller's memory
        if "Invalid job id" in result.stderr:
            return False
        raise UserError("squeue failed: %s" % (result.stderr.strip() or result.returncode))
    return bool(result.stdout.strip())


def submit(layout, pending, options, cpus):
    os.makedirs(layout.slurm, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    tasks = os.path.join(layout.slurm, "tasks_%s.txt" % stamp)
    with open(tasks, "w") as f:
        f.write("\n".join(pending) + "\n")
    script = os.path.join(layout.slurm, "array_%s.sh" % stamp)
    with open(script, "w") as f:
        f.write("#!/bin/sh\n# one run of the sweep %s per array task\n" % layout.out)
        f.write("exec %s %s --run-task %s %s\n" % (sys.executable, executable("tribo_sweep"), layout.out, tasks))
    os.chmod(script, 0o755)
    args = [_command("sbatch"), "--parsable", "--array=0-%d" % (len(pending) - 1), "--job-name=tribo_sweep",
            "--chdir=%s" % layout.out, "--output=%s" % os.path.join(layout.slurm, "%A_%a.log"),
            "--cpus-per-task=%d" % cpus]
    if options.partition:
        args.append("--partition=%s" % options.partition)
    if options.time_limit:
        args.append("--time=%s" % options.time_limit)
    args.append(script)
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        raise UserError("sbatch refused the job array: %s" % (result.stderr.strip() or result.returncode))
    job_id = result.stdout.strip().split(";")[0]
    with open(os.path.join(layout.slurm, "job.yaml"), "w") as f:
        yaml.safe_dump({"job_id": job_id, "tasks": tasks, "runs": pending}, f)
    return job_id


def run(layout, pending, options, progress, cpus):
    """Submits `pending` (or waits for this sweep's job still in the queue), waits unless --no-wait,
    and reports each run as it finishes. Returns True once every task has ended, None when not waiting."""
    job_file = os.path.join(layout.slurm, "job.yaml")
    job_id = None
    if os.path.isfile(job_file):
        with open(job_file) as f:
            job = yaml.safe_load(f) or {}
        if job.get("job_id") and _queued(job["job_id"]):
            job_id, runs = job["job_id"], [r for r in job.get("runs", []) if r in pending]
            print("[tribo_sweep] Slurm job %s of this sweep is still queued or running: waiting for it" % job_id,
                  flush=True)
    if job_id is None:
        job_id = submit(layout, pending, options, cpus)
        runs = pending
        print("[tribo_sweep] submitted Slurm job array %s (%d tasks)" % (job_id, len(runs)), flush=True)
    if not options.wait:
        print("[tribo_sweep] not waiting (--no-wait): the same command again collects, or waits for what is left",
              flush=True)
        return None
    reported = set()
    while True:
        queued = _queued(job_id)
        for run_id in runs:
            if run_id in reported:
                continue
            status = layout.status(run_id)
            if status.get("state") in FINAL:
                reported.add(run_id)
                progress.line(run_id, status, layout)
        if not queued:
            break
        time.sleep(POLL_SECONDS)
    for k, run_id in enumerate(runs):
        if run_id in reported:
            continue
        run_dir = layout.run_dir(run_id)
        os.makedirs(run_dir, exist_ok=True)
        from tribo_tools.sweep import write_status
        log = os.path.join(layout.slurm, "%s_%d.log" % (job_id, k))
        write_status(run_dir, state="failed", reason="the Slurm task ended without finishing the run (see %s)" % log)
        progress.line(run_id, layout.status(run_id), layout)
    return True


def run_task(argv):
    """In a Slurm array task: the run named by line SLURM_ARRAY_TASK_ID of the task file."""
    from tribo_tools.sweep import Layout, run_one
    if len(argv) != 2 or "SLURM_ARRAY_TASK_ID" not in os.environ:
        print("usage (inside a Slurm array task): tribo_sweep --run-task DIR TASKS", file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        runs = [line.strip() for line in f if line.strip()]
    index = int(os.environ["SLURM_ARRAY_TASK_ID"])
    try:
        return run_one(Layout(argv[0]), runs[index])
    except (UserError, IndexError) as error:
        print("tribo_sweep: task %d: %s" % (index, error), file=sys.stderr)
        return 1
