"""The node a Python user would write instead of srgnav_node: rclpy, with the numpy decision of
decision_numpy.py on every detection message, publishing `~/subgoal` stamped with the frame
(as srgnav_node does with publish_every_decision) and `goal_pose` when the goal changes.
With --echo it answers each frame at once without deciding: the floor of the measurement."""
import pathlib
import sys

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from srgnav_msgs.msg import DetectedObjectArray, RegionEstimate, RegionSubgoal

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from decision_numpy import NumpyDecision  # noqa: E402

SENSOR = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
COMMAND = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


class PeerNode(Node):
    def __init__(self, model_path, echo=False):
        super().__init__("srgnav")
        self.echo = echo
        self.decision = NumpyDecision(model_path)
        self.scores, self.target, self.goal = None, "", None
        self.create_subscription(DetectedObjectArray, "/detections", self.on_detections, SENSOR)
        self.create_subscription(PoseStamped, "/pose", lambda m: None, SENSOR)
        self.create_subscription(String, "/target", self.on_target, COMMAND)
        self.subgoal_pub = self.create_publisher(RegionSubgoal, "/srgnav/subgoal", LATCHED)
        self.goal_pub = self.create_publisher(PoseStamped, "/goal_pose", LATCHED)
        self.status_pub = self.create_publisher(String, "/srgnav/status", LATCHED)

    def on_target(self, msg):
        if msg.data in self.decision.object_embeddings and msg.data != self.target:
            self.target, self.scores = msg.data, self.decision.target_scores(msg.data)
            self.status_pub.publish(String(data=f"searching for a {msg.data}"))

    def on_detections(self, msg):
        if self.echo:
            subgoal = RegionSubgoal(target=self.target, mode=RegionSubgoal.EXPLORING)
            subgoal.header = msg.header
            self.subgoal_pub.publish(subgoal)
            return
        if self.scores is None:
            return
        known = [o for o in msg.objects if o.label in self.decision.object_index and np.isfinite([o.position.x, o.position.y, o.position.z]).all()]
        if not known:
            return
        labels = [o.label for o in known]
        positions = np.array([[o.position.x, o.position.y, o.position.z] for o in known])
        region, ranking = self.decision.decide(labels, positions, self.scores)
        best = self.decision.region_labels.index(ranking[0][0])
        centroid = positions[region == best].mean(axis=0)
        subgoal = RegionSubgoal(target=self.target, region=ranking[0][0], mode=RegionSubgoal.EXPLORING)
        subgoal.header = msg.header
        subgoal.header.frame_id = "map"
        subgoal.goal.header = subgoal.header
        subgoal.goal.pose.position.x, subgoal.goal.pose.position.y, subgoal.goal.pose.position.z = map(float, centroid)
        subgoal.candidates = [RegionEstimate(label=label, score=score) for label, score in ranking]
        self.subgoal_pub.publish(subgoal)
        if self.goal is None or np.hypot(*(centroid[:2] - self.goal[:2])) > 0.25:
            self.goal = centroid
            self.goal_pub.publish(subgoal.goal)


def main():
    rclpy.init()
    node = PeerNode(sys.argv[1], echo="--echo" in sys.argv[2:])
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
