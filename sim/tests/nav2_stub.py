"""A stand-in for Nav2's bt_navigator, as its own process (so a test can kill it): serves
nav2_msgs/action/NavigateToPose on /navigate_to_pose, accepts every goal, prints each as
`goal X Y` on stdout, and keeps it running until it is cancelled (or the process dies)."""
import sys
import time

import rclpy
from nav2_msgs.action import NavigateToPose
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node


def execute(handle):
    p = handle.request.pose.pose.position
    print(f"goal {p.x} {p.y}", flush=True)
    while not handle.is_cancel_requested and handle.is_active:
        time.sleep(0.05)
    if handle.is_cancel_requested:
        handle.canceled()
    return NavigateToPose.Result()


def main():
    rclpy.init()
    node = Node("nav2_stub")
    ActionServer(node, NavigateToPose, "/navigate_to_pose", execute_callback=execute, goal_callback=lambda _: GoalResponse.ACCEPT,
                 cancel_callback=lambda _: CancelResponse.ACCEPT, callback_group=ReentrantCallbackGroup())
    print("ready", flush=True)
    executor = MultiThreadedExecutor()
    executor.add_node(node)
    executor.spin()


if __name__ == "__main__":
    sys.exit(main())
