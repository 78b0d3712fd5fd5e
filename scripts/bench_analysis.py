"""The analysis benchmark: tribo_analyze on a 90 s bag of the 8 g bed with every topic at its default
rate (particles/states 50 Hz, shaker/state 1 kHz, bed/charge 100 Hz, collisions/stats 10 Hz). Simulating
90 s of 764 beads takes half an hour, so the bag is 2 s of a real run repeated 45 times in time (each
message's stamps shifted): the same messages, sizes and rates as a real 90 s bag. Made once, kept in
build/bench/. Prints one JSON line: wall time (s) and peak resident memory (MB) of the analysis. Run in the
devel space (build/devel/env.sh python3 scripts/bench_analysis.py), which has tribo_tools and rosbag."""
import json
import os
import resource
import struct
import subprocess
import sys
import time

import genpy
import rosbag
from tribo_tools.rig import executable, package_root

BENCH = os.path.join(package_root(), "build", "bench")
PIECE = 2.0  # s simulated
COPIES = 45  # 90 s


def make_bag(path):
    source = os.path.join(BENCH, "analysis_piece")
    subprocess.run([executable("tribo_run"), "--bed-mass", "0.008", "--duration", str(PIECE), "--seed", "1",
                    "--out", source, "--quiet"], check=True)
    with rosbag.Bag(os.path.join(source, "run.bag")) as src, rosbag.Bag(path + ".tmp", "w") as dst:
        messages = list(src.read_messages(raw=True))
        for copy in range(COPIES):
            shift = copy * PIECE
            for topic, raw, stamp in messages:
                if copy and stamp.to_sec() < 1e-6:
                    continue  # the previous copy's end is this copy's start
                datatype, data, md5, _pos, pytype = raw
                data = bytearray(data)
                secs, nsecs = struct.unpack_from("<II", data, 4)  # header.stamp after header.seq
                moved = genpy.Time(secs, nsecs) + genpy.Duration.from_sec(shift)
                struct.pack_into("<II", data, 4, moved.secs, moved.nsecs)
                dst.write(topic, (datatype, bytes(data), md5, pytype), stamp + genpy.Duration.from_sec(shift), raw=True)
    os.replace(path + ".tmp", path)


def main():
    os.makedirs(BENCH, exist_ok=True)
    bag = os.path.join(BENCH, "analysis_8g_90s.bag")
    if not os.path.isfile(bag):
        print("[bench_analysis] making %s (once)" % bag, file=sys.stderr)
        make_bag(bag)
        os.execv(sys.executable, [sys.executable] + sys.argv)  # so that the peak memory below is the analysis' own
    start = time.time()
    subprocess.run([executable("tribo_analyze"), bag, "--out", os.path.join(BENCH, "analysis_8g_90s"),
                    "--quiet"], check=True)
    wall = time.time() - start
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0  # kB -> MB
    print(json.dumps({"name": "analysis_8g_90s", "bag_MB": round(os.path.getsize(bag) / 1e6, 1),
                      "wall_seconds": round(wall, 2), "peak_rss_MB": round(peak, 1)}))


if __name__ == "__main__":
    main()
