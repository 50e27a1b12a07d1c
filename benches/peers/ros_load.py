"""Drives a navigation node over ROS 2 (Fast DDS, loopback): publishes pose and a detection
message of N objects at a fixed rate, stamped with the send time, and times each `~/subgoal`
that answers a frame (matched by stamp). Prints JSON: frames sent and answered, latency
p50/p99, the rate achieved, and the node's resident memory and CPU share over the run."""
import argparse
import json
import os
import signal
import time

import rclpy
from geometry_msgs.msg import Point, PoseStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from srgnav_msgs.msg import DetectedObject, DetectedObjectArray, RegionSubgoal

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def proc_figures(pid):
    status = dict(line.split(":", 1) for line in open(f"/proc/{pid}/status"))
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    cpu_seconds = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return int(status["VmRSS"].split()[0]), cpu_seconds


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))] if values else float("nan")


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--frames", required=True, help="frames file from peer_bench decision (its detections)")
    p.add_argument("--pid", type=int, required=True, help="the node's process id, for memory and CPU")
    p.add_argument("--objects", type=int, default=100)
    p.add_argument("--rates", default="10,100", help="messages per second, comma-separated, one run each")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--fresh", action="store_true", help="move every object 50 m each message, so every frame is new to the node's memory")
    args = p.parse_args()
    detections = json.load(open(args.frames))["detections"][: args.objects]

    rclpy.init()
    node = Node("srgnav_bench_load")
    answers = {}
    node.create_subscription(RegionSubgoal, "/srgnav/subgoal", lambda m: answers.setdefault((m.header.stamp.sec, m.header.stamp.nanosec), time.time_ns()), RELIABLE)
    target = node.create_publisher(String, "/target", RELIABLE)
    pose = node.create_publisher(PoseStamped, "/pose", RELIABLE)
    frames = node.create_publisher(DetectedObjectArray, "/detections", RELIABLE)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (all(x.get_subscription_count() for x in (target, pose, frames)) and node.count_publishers("/srgnav/subgoal")):
        rclpy.spin_once(node, timeout_sec=0.05)
    message = DetectedObjectArray()
    message.header.frame_id = "map"
    message.objects = [DetectedObject(label=d["label"], confidence=-1.0, position=Point(x=d["position"][0], y=d["position"][1], z=d["position"][2])) for d in detections]
    here = PoseStamped()
    here.header.frame_id = "map"

    def send(stamp_ns):
        if args.fresh:
            for o in message.objects:
                o.position.x += 50.0
        for msg in (here, message):
            msg.header.stamp.sec, msg.header.stamp.nanosec = stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000
        pose.publish(here)
        frames.publish(message)
        return (here.header.stamp.sec, here.header.stamp.nanosec)

    # warm up: the target taken and a few frames answered
    for _ in range(50):
        target.publish(String(data="sink"))
        key = send(time.time_ns())
        end = time.monotonic() + 0.1
        while key not in answers and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.01)
        if key in answers:
            break
    runs = []
    for rate in [float(r) for r in args.rates.split(",")]:
        answers.clear()
        sent = {}
        rss0, cpu0 = proc_figures(args.pid)
        start = time.monotonic()
        period, tick = 1.0 / rate, 0
        while time.monotonic() - start < args.seconds:
            now_ns = time.time_ns()
            sent[send(now_ns)] = now_ns
            tick += 1
            while True:
                left = start + tick * period - time.monotonic()
                rclpy.spin_once(node, timeout_sec=max(0.0, min(left, 0.005)))
                if left <= 0:
                    break
        elapsed = time.monotonic() - start
        end = time.monotonic() + 1.0
        while time.monotonic() < end and len(answers) < len(sent):
            rclpy.spin_once(node, timeout_sec=0.01)
        rss, cpu = proc_figures(args.pid)
        latencies = [(answers[k] - t) / 1e6 for k, t in sent.items() if k in answers]
        runs.append({"rate": rate, "achieved_rate": len(sent) / elapsed, "sent": len(sent), "answered": len(latencies),
                     "p50_ms": percentile(latencies, 0.5), "p99_ms": percentile(latencies, 0.99),
                     "rss_kb": rss, "cpu_share": (cpu - cpu0) / elapsed})
    print(json.dumps(runs))
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: os._exit(1))
    main()
