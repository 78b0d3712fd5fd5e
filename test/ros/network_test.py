#!/usr/bin/env python3
"""The default rig listens on loopback only (README "Network"): every listening TCP socket of the master
and of every node of the rig (ours, the test's own, rosbag record, rosout where there is one) is bound to 127.0.0.1 or ::1, and the nodes
advertise themselves at 127.0.0.1, so that a machine whose hostname does not resolve runs the rig too."""
import os
import time
import unittest
import xmlrpc.client

import rosgraph
import rosnode
import rospy
import rostest

LOOPBACK = {"0100007F", "00000000000000000000000001000000"}  # 127.0.0.1 and ::1 as /proc/net/tcp{,6} write them


def listening_sockets():
    """{socket inode: (local address hex, port)} of every TCP socket in LISTEN state."""
    found = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(table):
            continue
        with open(table) as f:
            next(f)
            for line in f:
                fields = line.split()
                address, port = fields[1].split(":")
                if fields[3] == "0A":  # LISTEN
                    found[fields[9]] = (address, int(port, 16))
    return found


def socket_inodes(pid):
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    return inodes


class NetworkTest(unittest.TestCase):
    def test_every_port_of_the_rig_listens_on_loopback(self):
        rospy.init_node("network_test")
        for name in ("simulator/save_checkpoint", "shaker/set_drive", "electrometer/measure"):
            rospy.wait_for_service(name, timeout=60)
        expected = {"/simulator", "/shaker", "/electrometer"}  # and rosout, where roslaunch starts one
        start = time.monotonic()
        while not expected <= set(rosnode.get_node_names()) and time.monotonic() - start < 30:
            time.sleep(0.2)
        master = rosgraph.Master("/network_test")
        pids = {"master": master.getPid()}
        for node in rosnode.get_node_names():
            uri = rosnode.get_api_uri(master, node)
            self.assertTrue(uri.startswith("http://127.0.0.1:"), f"{node} advertises {uri}, not 127.0.0.1")
            code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/network_test")
            self.assertEqual(code, 1, node)
            pids[node] = pid
        self.assertTrue(expected <= set(pids), f"nodes seen: {sorted(pids)}")
        self.assertTrue(any("record" in n for n in pids), f"no rosbag record among {sorted(pids)}")
        listening = listening_sockets()
        checked = 0
        for node, pid in pids.items():
            for inode in socket_inodes(pid) & set(listening):
                address, port = listening[inode]
                self.assertIn(address, LOOPBACK, f"{node} (pid {pid}) listens on port {port} of {address}, not loopback")
                checked += 1
        # each roscpp node has an XML-RPC and a TCPROS server; the master and rospy nodes one or more
        self.assertGreaterEqual(checked, 2 * len(pids) - 2, "fewer listening sockets than the rig has servers")


if __name__ == "__main__":
    rostest.rosrun("tribo_rig", "network", NetworkTest)
