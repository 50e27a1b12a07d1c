"""A stand-in for Nav2's bt_navigator, as its own process (so a test can kill it): serves
nav2_msgs/action/NavigateToPose on /navigate_to_pose, accepts every goal and prints each as
`goal X Y` on stdout. How it answers is its one argument:

- `run` (the default): keeps each goal running until it is cancelled (or the process dies);
- `succeed`, `abort`: ends each goal after 0.3 s, succeeded, or aborted with the planner
  server's NO_VALID_PATH (208), printing `succeeded X Y` or `aborted X Y`;
- `stall`: keeps each goal running and sends feedback every 0.1 s with the same
  `distance_remaining` (5 m): a robot on a detour that never gets shorter."""
import sys
import time

import rclpy
from nav2_msgs.action import NavigateToPose
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node

NO_VALID_PATH = 208
STALLED_DISTANCE = 5.0


def execute(handle, answer):
    p = handle.request.pose.pose.position
    print(f"goal {p.x} {p.y}", flush=True)
    started = time.monotonic()
    while not handle.is_cancel_requested and handle.is_active:
        if answer in ("succeed", "abort") and time.monotonic() - started >= 0.3:
            if answer == "succeed":
                handle.succeed()
                print(f"succeeded {p.x} {p.y}", flush=True)
                return NavigateToPose.Result()
            handle.abort()
            print(f"aborted {p.x} {p.y}", flush=True)
            return NavigateToPose.Result(error_code=NO_VALID_PATH, error_msg="no valid path")
        if answer == "stall":
            feedback = NavigateToPose.Feedback()
            feedback.distance_remaining = STALLED_DISTANCE
            handle.publish_feedback(feedback)
        time.sleep(0.1)
    if handle.is_cancel_requested:
        handle.canceled()
    return NavigateToPose.Result()


def main():
    answer = sys.argv[1] if len(sys.argv) > 1 else "run"
    if answer not in ("run", "succeed", "abort", "stall"):
        print(f"nav2_stub: unknown answer {answer!r}: run, succeed, abort or stall", file=sys.stderr)
        return 2
    rclpy.init()
    node = Node("nav2_stub")
    ActionServer(node, NavigateToPose, "/navigate_to_pose", execute_callback=lambda h: execute(h, answer),
                 goal_callback=lambda _: GoalResponse.ACCEPT, cancel_callback=lambda _: CancelResponse.ACCEPT,
                 callback_group=ReentrantCallbackGroup())
    print("ready", flush=True)
    executor = MultiThreadedExecutor()
    executor.add_node(node)
    executor.spin()


if __name__ == "__main__":
    sys.exit(main())
