"""Drives a navigation node over ROS 2 (Fast DDS, loopback): publishes pose and a detection
message of N objects at a fixed rate, stamped with the send time, and times each `~/subgoal`
that answers a frame (matched by stamp). Prints JSON: frames sent and answered, latency
p50/p99, the rate achieved, and the node's resident memory and CPU share over the run; with
--sample-every, the same figures for each window of that many seconds (the soak's samples)."""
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


class Window:
    """The frames sent since `start`, for one sample of a long run."""

    def __init__(self, start, cpu_seconds):
        self.start, self.cpu_seconds, self.keys = start, cpu_seconds, []

    def close(self, run_start, sent, answers, pid):
        """The window's figures. Answers still on their way count as unanswered: a window is
        closed right after its last frame, so the last few miss by design and the share answered
        is a lower bound."""
        rss, cpu = proc_figures(pid)
        now = time.monotonic()
        latencies = [(answers[k] - sent[k]) / 1e6 for k in self.keys if k in answers]
        return {"at_s": now - run_start, "sent": len(self.keys), "answered": len(latencies), "p50_ms": percentile(latencies, 0.5),
                "p99_ms": percentile(latencies, 0.99), "rss_kb": rss, "cpu_seconds": cpu,
                "cpu_share": (cpu - self.cpu_seconds) / max(now - self.start, 1e-9)}


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--frames", required=True, help="frames file from peer_bench decision (its detections)")
    p.add_argument("--pid", type=int, required=True, help="the node's process id, for memory and CPU")
    p.add_argument("--objects", type=int, default=100)
    p.add_argument("--rates", default="10,100", help="messages per second, comma-separated, one run each")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--fresh", action="store_true", help="move every object 50 m each message, so every frame is new to the node's memory")
    p.add_argument("--cycle", type=int, default=0, help="with --fresh, come back to the first place after this many messages "
                                                        "(coordinates stay bounded over a long run; 0: never)")
    p.add_argument("--sample-every", type=float, default=0.0, help="also report each window of this many seconds (0: none)")
    p.add_argument("--targets", default="sink", help="comma-separated targets, taken in turn")
    p.add_argument("--new-target-every", type=float, default=0.0, help="seconds between new targets, each a new episode (0: one episode)")
    args = p.parse_args()
    targets = args.targets.split(",")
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

    sends = [0]

    def send(stamp_ns):
        if args.fresh:
            back = args.cycle and sends[0] % args.cycle == args.cycle - 1
            for o in message.objects:
                o.position.x += -50.0 * (args.cycle - 1) if back else 50.0
        sends[0] += 1
        for msg in (here, message):
            msg.header.stamp.sec, msg.header.stamp.nanosec = stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000
        pose.publish(here)
        frames.publish(message)
        return (here.header.stamp.sec, here.header.stamp.nanosec)

    # warm up: the target taken and a few frames answered
    for _ in range(50):
        target.publish(String(data=targets[0]))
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
        samples, window = [], Window(start, cpu0)
        episodes = 0
        while time.monotonic() - start < args.seconds:
            now = time.monotonic()
            if args.new_target_every and now - start >= (episodes + 1) * args.new_target_every:
                episodes += 1
                target.publish(String(data=targets[episodes % len(targets)]))
            now_ns = time.time_ns()
            key = send(now_ns)
            sent[key] = now_ns
            window.keys.append(key)
            tick += 1
            while True:
                left = start + tick * period - time.monotonic()
                rclpy.spin_once(node, timeout_sec=max(0.0, min(left, 0.005)))
                if left <= 0:
                    break
            if args.sample_every and time.monotonic() - window.start >= args.sample_every:
                samples.append(window.close(start, sent, answers, args.pid))
                window = Window(time.monotonic(), samples[-1]["cpu_seconds"])
        elapsed = time.monotonic() - start
        end = time.monotonic() + 1.0
        while time.monotonic() < end and len(answers) < len(sent):
            rclpy.spin_once(node, timeout_sec=0.01)
        if args.sample_every and window.keys:  # the last window, shorter, its answers all in
            samples.append(window.close(start, sent, answers, args.pid))
        rss, cpu = proc_figures(args.pid)
        latencies = [(answers[k] - t) / 1e6 for k, t in sent.items() if k in answers]
        runs.append({"rate": rate, "achieved_rate": len(sent) / elapsed, "sent": len(sent), "answered": len(latencies),
                     "p50_ms": percentile(latencies, 0.5), "p99_ms": percentile(latencies, 0.99),
                     "rss_kb": rss, "cpu_share": (cpu - cpu0) / elapsed, "episodes": episodes + 1, "samples": samples})
    print(json.dumps(runs))
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: os._exit(1))
    main()
