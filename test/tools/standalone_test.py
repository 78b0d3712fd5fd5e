"""The project stands alone: no file of it refers to the planning folder beside a checkout (the one
`git clone` does not bring), so nothing can read it at run, test or bench time."""
import os
import subprocess
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUTSIDE = "../" + "shared"  # spelled in two pieces, so that this file does not name it itself


def project_files():
    try:
        listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
        return [os.path.join(ROOT, p) for p in listed.splitlines()]
    except (OSError, subprocess.CalledProcessError):  # an export without .git: every file but the build's
        found = []
        for top, dirs, files in os.walk(ROOT):
            dirs[:] = [d for d in dirs if d not in ("build", "runs", ".git")]
            found += [os.path.join(top, f) for f in files]
        return found


class StandaloneTest(unittest.TestCase):
    def test_no_file_refers_outside_the_project(self):
        offenders = []
        for path in project_files():
            try:
                with open(path, "rb") as f:
                    if OUTSIDE.encode() in f.read():
                        offenders.append(os.path.relpath(path, ROOT))
            except OSError:
                pass
        self.assertEqual(offenders, [], "these files refer to %s, which a clone does not have" % OUTSIDE)


if __name__ == "__main__":
    unittest.main()
