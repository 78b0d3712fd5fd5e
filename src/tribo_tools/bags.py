"""Reading rig bags (docs/rig.md topics), simulated or recorded from real instruments, into time series.

Stamps are taken as they are (sim time from the simulator, wall-clock time from a real rig): nothing
here assumes they start at 0. Several bags are joined in time order. A bag that was not closed (a run
killed mid-write) is reindexed in a temporary copy, never in place.
"""
import math
import os
import shutil
import struct
import tempfile

import numpy as np

from tribo_tools import UserError

TOPICS = {
    "particles/states": "tribo_rig/ParticleStates",
    "shaker/state": "tribo_rig/ShakerState",
    "shaker/drive": "tribo_rig/ShakerDrive",
    "bed/charge": "tribo_rig/BedCharge",
    "electrometer/reading": "tribo_rig/ElectrometerReading",
    "collisions/stats": "tribo_rig/CollisionStats",
}
CONTACT_TYPES = ("bead_bead", "bead_plate", "bead_side_wall", "bead_lid")


def _topic_key(topic):
    """'/rig1/bed/charge' -> 'bed/charge': topics are relative (docs/rig.md), so a namespaced rig's bag
    reads the same. Returns None for a topic the tools do not use."""
    name = topic.lstrip("/")
    for key in TOPICS:
        if name == key or name.endswith("/" + key):
            return key
    return None


class Series:
    """Columns of equal length, as numpy arrays, in time order (column 't' in s)."""

    def __init__(self, columns):
        self.columns = columns

    def __len__(self):
        return len(self.columns["t"]) if "t" in self.columns else 0

    def __getitem__(self, name):
        return self.columns[name]

    def __contains__(self, name):
        return name in self.columns


class _Collector:
    def __init__(self, names):
        self.names = names
        self.rows = []

    def add(self, row):
        self.rows.append(row)

    def series(self):
        if not self.rows:
            return Series({name: np.zeros(0) for name in self.names})
        data = np.array(self.rows, dtype=float)
        order = np.argsort(data[:, 0], kind="stable")
        data = data[order]
        return Series({name: data[:, k] for k, name in enumerate(self.names)})


def _stamp(msg):
    return msg.header.stamp.secs + 1e-9 * msg.header.stamp.nsecs


class StatesReader:
    """particles/states decoded straight from the serialised bytes (a 764-bead message holds ~2300
    Points, far too many to make Python objects of at 50 Hz): header, radius[], position[],
    velocity[], angular_velocity[], charge[]. Falls back to the deserialised message when the bytes
    are not of that layout (another message version)."""

    @staticmethod
    def decode(raw, message_class):
        data = raw
        try:
            _seq, secs, nsecs, frame_len = struct.unpack_from("<IIII", data, 0)
            offset = 16 + frame_len
            arrays = []
            for width in (1, 3, 3, 3, 1):
                (count,) = struct.unpack_from("<I", data, offset)
                offset += 4
                end = offset + 8 * width * count
                if end > len(data):
                    raise ValueError("short")
                arrays.append(np.frombuffer(data, dtype="<f8", count=width * count, offset=offset)
                              .reshape(count, width) if width == 3 else
                              np.frombuffer(data, dtype="<f8", count=count, offset=offset))
                offset = end
            counts = {len(a) for a in arrays}
            if offset != len(data) or len(counts) != 1:
                raise ValueError("layout")
            return secs + 1e-9 * nsecs, arrays[0], arrays[1], arrays[4]
        except (struct.error, ValueError):
            msg = message_class()
            msg.deserialize(raw)
            position = np.array([[p.x, p.y, p.z] for p in msg.position]).reshape(-1, 3)
            return _stamp(msg), np.array(msg.radius), position, np.array(msg.charge)


def nearest_rank(values, fraction):
    """The nearest-rank percentile (the simulator's own definition, bed.cpp bead_heights)."""
    n = len(values)
    k = min(n - 1, int(math.ceil(fraction * n)) - 1)
    return float(np.partition(values, k)[k])


class BagData:
    """What the analysis reads from one or more bags of one run (or of one experiment)."""

    def __init__(self):
        self.paths = []
        self.notes = []  # said once to the user: reindexed bags, skipped topics
        self.topics = set()  # topic keys present (with at least one message)
        self.shaker = None
        self.drive = None
        self.bed_charge = None
        self.electrometer = None
        self.collisions = None
        self.heights = None  # per particles/states: t, mean, p95, max (m, above the plate's mean position)
        self.first_states = None  # (t, radius, position, charge) of the first and last particles/states
        self.last_states = None


def _open(path, notes, workdir):
    import rosbag  # Debian's python3-rosbag; imported here so that --help works without it
    if not os.path.exists(path):
        raise UserError("%s: no such file" % path)
    if os.path.isdir(path):
        raise UserError("%s is a directory, not a bag (give the .bag file, e.g. %s/run.bag)" % (path, path))
    try:
        with open(path, "rb") as f:
            magic = f.read(13)
    except OSError as error:
        raise UserError("%s: cannot read: %s" % (path, error.strerror))
    if not magic.startswith(b"#ROSBAG V2.0"):
        raise UserError("%s is not a ROS bag (format 2.0): it does not start with '#ROSBAG V2.0'" % path)
    try:
        return rosbag.Bag(path)
    except rosbag.ROSBagUnindexedException:
        pass
    except rosbag.ROSBagException as error:
        raise UserError("%s: not a readable bag: %s" % (path, error))
    except Exception as error:  # a truncated header raises struct or value errors
        raise UserError("%s: not a readable bag: %s" % (path, error))
    # Not closed (a run killed while writing): reindex a copy, as `rosbag reindex` would, and use it.
    copy = os.path.join(workdir, "%d_%s" % (len(os.listdir(workdir)), os.path.basename(path)))
    shutil.copyfile(path, copy)
    try:
        bag = rosbag.Bag(copy, "a", allow_unindexed=True)
        for _ in bag.reindex():
            pass
        bag.close()
        bag = rosbag.Bag(copy)
    except Exception as error:
        raise UserError("%s: not closed, and reindexing a copy failed: %s" % (path, error))
    if bag.get_message_count() == 0:
        raise UserError("%s was not closed (a run cut short?) and holds no complete chunk: nothing to "
                        "recover" % path)
    notes.append("%s was not closed (a run cut short?): reindexed a copy; using the %d messages it "
                 "recovered (the original is untouched)" % (path, bag.get_message_count()))
    return bag


def read_bags(paths):
    """Reads the rig topics of `paths` (joined in time order)."""
    if not paths:
        raise UserError("no bag given")
    data = BagData()
    shaker = _Collector(["t", "displacement", "velocity", "acceleration", "frequency", "amplitude", "gamma"])
    drive = _Collector(["t", "enabled", "frequency", "amplitude", "phase", "ramp_duration"])
    charge = _Collector(["t", "bead_charge", "plate_charge", "side_wall_charge", "lid_charge", "bead_count",
                         "bed_mass"])
    meter = _Collector(["t", "charge", "specific_charge", "bed_mass", "range", "overrange", "valid"])
    stats_names = ["t", "window"]
    for kind in CONTACT_TYPES:
        stats_names += [kind + "." + f for f in ("count", "rate", "mean_impact_speed", "charge_transferred",
                                                 "charge_relaxed")]
    stats = _Collector(stats_names)
    heights = _Collector(["t", "mean", "p95", "max"])
    first = last = None

    workdir = tempfile.mkdtemp(prefix="tribo_analyze_")
    try:
        for path in paths:
            bag = _open(path, data.notes, workdir)
            data.paths.append(path)
            info = bag.get_type_and_topic_info().topics
            wanted = {}
            for topic, topic_info in info.items():
                key = _topic_key(topic)
                if key is None:
                    continue
                if topic_info.msg_type != TOPICS[key]:
                    data.notes.append("%s: topic %s has type %s, not %s: left out" %
                                      (path, topic, topic_info.msg_type, TOPICS[key]))
                    continue
                wanted[topic] = key
            if not wanted:
                bag.close()
                continue
            read = 0
            try:
                for topic, raw, _t in bag.read_messages(topics=list(wanted), raw=True):
                    read += 1
                    key = wanted[topic]
                    data.topics.add(key)
                    _datatype, payload, _md5, _pos, message_class = raw
                    if key == "particles/states":
                        t, radius, position, q = StatesReader.decode(payload, message_class)
                        if len(q) == 0:
                            continue
                        z = position[:, 2]
                        heights.add((t, float(np.mean(z)), nearest_rank(z, 0.95), float(np.max(z))))
                        if first is None or t < first[0]:
                            first = (t, radius.copy(), position.copy(), q.copy())
                        if last is None or t >= last[0]:
                            last = (t, radius.copy(), position.copy(), q.copy())
                        continue
                    msg = message_class()
                    msg.deserialize(payload)
                    t = _stamp(msg)
                    if key == "shaker/state":
                        shaker.add((t, msg.displacement, msg.velocity, msg.acceleration, msg.frequency, msg.amplitude,
                                    msg.relative_acceleration))
                    elif key == "shaker/drive":
                        drive.add((t, float(msg.enabled), msg.frequency, msg.amplitude, msg.phase, msg.ramp_duration))
                    elif key == "bed/charge":
                        charge.add((t, msg.bead_charge, msg.plate_charge, msg.side_wall_charge, msg.lid_charge,
                                    msg.bead_count, msg.bed_mass))
                    elif key == "electrometer/reading":
                        meter.add((t, msg.charge, msg.specific_charge, msg.bed_mass, msg.range, float(msg.overrange),
                                   float(msg.valid)))
                    elif key == "collisions/stats":
                        row = [t, msg.window]
                        for kind in CONTACT_TYPES:
                            s = getattr(msg, kind)
                            row += [s.count, s.rate, s.mean_impact_speed, s.charge_transferred, s.charge_relaxed]
                        stats.add(row)
            except Exception as error:  # a damaged chunk or message (found by test/fuzz/fuzz_bags.py)
                data.notes.append("%s is damaged around its message %d on the rig topics (%s: %s): the analysis "
                                  "uses the messages before it; `rosbag check` tells more" %
                                  (path, max(read, 1), type(error).__name__, error))
            bag.close()
    finally:
        shutil.rmtree(workdir, ignore_errors=True)

    data.shaker = shaker.series()
    data.drive = drive.series()
    data.bed_charge = charge.series()
    data.electrometer = meter.series()
    data.collisions = stats.series()
    data.heights = heights.series()
    data.first_states, data.last_states = first, last
    return data
