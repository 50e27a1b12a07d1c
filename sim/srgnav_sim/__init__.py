"""srgnav's mock world: ObjectNav episodes over ROS 2 against srgnav_node (see `python -m srgnav_sim --help`)."""

# What srgnav_node must be run with for the world to step in lockstep with it: a subgoal for
# every frame, decided on the map of the frame's time, no frame dropped for coming too fast.
# Here, free of ROS, so that --help, the world's errors and the tests say the same.
LOCKSTEP_PARAMETERS = ("publish_every_decision:=true", "wait_for_map:=true", "max_frame_rate:=0")
# --stack also: detections as vision_msgs, the pose from tf, goals to Nav2's NavigateToPose, and
# only the transforms of a frame's own time (an older one, which a robot's tolerance allows, is
# another step's pose here: a frame that comes before its /tf waits for it)
STACK_PARAMETERS = ("detections_type:=vision_msgs", "pose_type:=tf", "goal_interface:=navigate_to_pose", "transform_tolerance:=0",
                    *LOCKSTEP_PARAMETERS)


def ros_args(parameters) -> str:
    """The parameters as srgnav_node's command line takes them."""
    return " ".join(f"-p {p}" for p in parameters)
