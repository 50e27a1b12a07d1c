"""Command line of the mock world."""
import argparse
import signal
import sys

from . import world


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m srgnav_sim",
        description="A mock ROS 2 world for srgnav_node. It reads a world file (`srgnav export-world`) and an episodes file "
                    "(`srgnav episodes`), and for each episode of the world's scene publishes the target, the robot pose and "
                    "the detected objects, moves the robot along the navigation graph towards the node's subgoal (0.3 m "
                    "steps, 30 degree turns), ends the episode on success (within 1.0 m of a target instance) or at the step "
                    "budget, and appends Success, SPL, SoftSPL and DTS per episode to the results file. It steps in lockstep "
                    "with the node, which must run with `-p publish_every_decision:=true`.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--world", required=True, help="world file from `srgnav export-world`")
    p.add_argument("--episodes", required=True, help="episodes file (JSON lines) from `srgnav episodes`; those of other scenes are skipped")
    p.add_argument("--results", required=True, help="results file to write (JSON lines, one episode a line)")
    p.add_argument("--resume", action="store_true", help="keep the results file and skip the episodes already in it")
    p.add_argument("--trace-dir", help="also write each episode's path and subgoals here, for `srgnav plot-episode`")
    noise = p.add_argument_group("detector noise (seeded)")
    noise.add_argument("--position-noise", type=float, default=0.0, help="standard deviation of each detection's x and y, metres")
    noise.add_argument("--miss-rate", type=float, default=0.0, help="chance that an object in view is not detected")
    noise.add_argument("--false-positives", type=float, default=0.0, help="mean number of false detections per frame")
    noise.add_argument("--seed", type=int, default=0, help="seed of the noise")
    topics = p.add_argument_group("topics")
    topics.add_argument("--target-topic", default="/target")
    topics.add_argument("--pose-topic", default="/pose")
    topics.add_argument("--detections-topic", default="/detections")
    topics.add_argument("--detections-frame", default="map", help="frame of the published detections: map, or the node's robot_frame (base_link)")
    topics.add_argument("--subgoal-topic", default="/srgnav/subgoal")
    topics.add_argument("--status-topic", default="/srgnav/status")
    timing = p.add_argument_group("timing")
    timing.add_argument("--discovery-timeout", type=float, default=60.0, help="seconds to wait for srgnav_node's topics to match")
    timing.add_argument("--reply-timeout", type=float, default=2.0, help="seconds to wait for the node's answer to a frame before sending it again")
    timing.add_argument("--patience", type=int, default=200, help="decisions without moving before an episode is ended")
    p.add_argument("--quiet", action="store_true", help="no progress line per episode")
    return p


def _stop(signum, frame):
    """SIGTERM ends like Ctrl-C: the episodes written so far stay in the results file."""
    raise KeyboardInterrupt


def main(argv=None) -> int:
    options = parser().parse_args(argv)
    if not (options.position_noise >= 0 and 0 <= options.miss_rate <= 1 and options.false_positives >= 0 and options.patience >= 1):
        parser().error("--position-noise and --false-positives must be >= 0, --miss-rate in [0, 1], --patience >= 1")
    signal.signal(signal.SIGTERM, _stop)
    from . import node  # rclpy is only needed from here on: --help works without ROS
    try:
        return node.run(options)
    except (world.WorldFileError, node.NodeSilent) as e:
        print(f"srgnav_sim: error: {e}", file=sys.stderr)
        return 2 if isinstance(e, world.WorldFileError) else 1
    except KeyboardInterrupt:
        print("srgnav_sim: stopped", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
