#!/usr/bin/env python3
"""Mutation fuzzing of the Python tools' bag reader (tribo_tools.bags.read_bags: tribo_analyze, tribo_sweep
and tribo_calibrate read every bag through it). libFuzzer drives C++ only, so this is its Python twin:
inputs are the seed bags with random damage (bytes flipped or overwritten, lengths set to extremes,
regions zeroed, repeated or cut, the file truncated), each read in this process under a 10 s alarm. The
reader must either read the bag or refuse it with one UserError; any other exception, or a hang, is a
crash, and its input is kept in the crashes directory (scripts/fuzz replays those first).

With --command, the reader is a program instead (tribo_snapshot, the C++ one, through rosbag's library):
each input is given to it as {bag}; it must exit 0, or 1 with a message on stderr; a signal (a crash, an
abort, a sanitizer), another status, silence or 20 s is a crash.

fuzz_bags.py --seconds N --seed S --crashes DIR [--replay] [--command "PROGRAM ARGS {bag}"] FILE..."""
import argparse
import contextlib
import hashlib
import io
import os
import random
import shlex
import signal
import subprocess
import sys
import tempfile
import time
import traceback

from tribo_tools import UserError
from tribo_tools.bags import read_bags

HANG_SECONDS = 10
EXTREMES = [b"\x00\x00\x00\x00", b"\xff\xff\xff\xff", b"\xff\xff\xff\x7f", b"\x00\x00\x00\x80", b"\x01\x00\x00\x00"]


class Hang(BaseException):  # not an Exception: the reader's own handlers must not take it
    pass


def mutate(data, rng):
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        if not data:
            break
        kind = rng.randrange(7)
        at = rng.randrange(len(data))
        if kind == 0:    # flip bits
            data[at] ^= 1 << rng.randrange(8)
        elif kind == 1:  # random bytes
            n = rng.randint(1, 16)
            data[at:at + n] = bytes(rng.randrange(256) for _ in range(n))
        elif kind == 2:  # a length or a count at its extreme (rosbag's fields are little-endian uint32)
            data[at:at + 4] = rng.choice(EXTREMES)
        elif kind == 3:  # a region zeroed
            n = rng.randint(1, 256)
            data[at:at + n] = bytes(min(n, len(data) - at))
        elif kind == 4:  # a region repeated
            n = rng.randint(1, 512)
            data[at:at] = data[at:at + n]
        elif kind == 5:  # a region cut out
            del data[at:at + rng.randint(1, 512)]
        else:            # truncated, as a killed writer leaves it
            del data[at:]
    return bytes(data)


def try_program(command, path):
    """None if the program read the bag or refused it with one message; else what went wrong."""
    argv = [word.replace("{bag}", path) for word in shlex.split(command)]
    try:
        done = subprocess.run(argv, capture_output=True, text=True, errors="replace", timeout=2 * HANG_SECONDS)
    except subprocess.TimeoutExpired:
        return "hang: %s took more than %d s" % (argv[0], 2 * HANG_SECONDS)
    if done.returncode == 0 or (done.returncode == 1 and done.stderr.strip()):
        return None
    return "%s exited with %d%s:\n%s" % (argv[0], done.returncode,
                                        " (a signal)" if done.returncode < 0 else "", done.stderr[-2000:])


def try_one(data, workdir, command=None):
    """None if the reader read the bag or refused it with a UserError; else the traceback."""
    path = os.path.join(workdir, "input.bag")
    with open(path, "wb") as f:
        f.write(data)
    if command:
        return try_program(command, path)
    signal.alarm(HANG_SECONDS)
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # rosbag's own warnings about the damage
            read_bags([path])
    except UserError:
        pass
    except Hang:
        return "hang: read_bags took more than %d s" % HANG_SECONDS
    except Exception:  # anything else escaped the reader: a crash
        return traceback.format_exc()
    finally:
        signal.alarm(0)
    return None


def keep(data, crashes, report):
    os.makedirs(crashes, exist_ok=True)
    name = os.path.join(crashes, "crash-" + hashlib.sha1(data).hexdigest() + ".bag")
    with open(name, "wb") as f:
        f.write(data)
    print("[fuzz] bags: FOUND one, kept as %s:\n%s" % (os.path.relpath(name), report), file=sys.stderr)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=60)
    p.add_argument("--seed", type=int, default=0, help="0: random")
    p.add_argument("--crashes", required=True)
    p.add_argument("--replay", action="store_true", help="read each FILE once, unmutated (the kept crashes)")
    p.add_argument("--command", help="a program that reads the bag {bag} instead of read_bags")
    p.add_argument("files", nargs="+")
    a = p.parse_args()

    def on_alarm(_signum, _frame):
        raise Hang()
    signal.signal(signal.SIGALRM, on_alarm)
    inputs = []
    for name in a.files:
        with open(name, "rb") as f:
            inputs.append(f.read())
    rng = random.Random(a.seed or None)
    found = 0
    with tempfile.TemporaryDirectory(prefix="tribo_fuzz_bags_") as workdir:
        if a.replay:
            for name, data in zip(a.files, inputs):
                report = try_one(data, workdir, a.command)
                if report:
                    print("[fuzz] bags: %s fails again:\n%s" % (name, report), file=sys.stderr)
                    found += 1
            return 1 if found else 0
        start = time.monotonic()
        tried = 0
        while time.monotonic() - start < a.seconds:
            data = mutate(rng.choice(inputs), rng)
            tried += 1
            report = try_one(data, workdir, a.command)
            if report:
                keep(data, a.crashes, report)
                found += 1
                if found >= 5:
                    break
    print("[fuzz] %s: %d inputs in %.0f s, %s" % ("bags (%s)" % os.path.basename(shlex.split(a.command)[0])
                                                if a.command else "bags", tried, a.seconds, "%d crash(es)" % found if found else
                                                   "no crash or hang"), file=sys.stderr)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
