# Parameters of srgnav_node, in the ROS 2 parameter-file shape:
#   srgnav_node --ros-args --params-file config/srgnav.yaml
# `/**` matches the node under any name and namespace (rcl's wildcard; `srgnav:` would match
# only /srgnav, and `robot1: srgnav:` only /robot1/srgnav).
# Every parameter is listed with its default (src/ros/params.rs says what each does).
/**:
  ros__parameters:
    model_path: models/default_model.json   # from `srgnav train` and `srgnav tune`
    policy: srgnav                           # or paper: the visible region most like the target
    # Algorithm 1
    k: 4
    max_distance: 10.0
    smoothing_strength: 1.0
    confidence_weighting: false
    min_confidence: 0.0
    # navigator
    success_distance: 1.0
    reach_margin: 0.25                       # a stop within success_distance - reach_margin of the target's box
    max_steps: 350
    cluster_distance: 3.0
    explored_radius: 2.0
    memory_capacity: 2000
    max_detections_per_message: 500
    max_frame_rate: 200.0                    # detection frames a second per publisher, beyond it dropped (0: no limit, lockstep simulators)
    # frames and poses
    map_frame: map
    robot_frame: base_link
    pose_type: pose_stamped                  # or odometry (nav_msgs/Odometry), or tf (map_frame -> robot_frame)
    transform_tolerance: 0.1                 # a transform this much older than asked for is used (s)
    # detections
    detections_type: srgnav                  # or vision_msgs (vision_msgs/Detection3DArray, any tf frame)
    label_info_topic: label_info             # the detector's vision_msgs/LabelInfo (numeric class ids)
    label_map_path: ""                       # e.g. config/label_maps/coco_to_mpcat40.yaml: detector classes -> model classes
    # goals and tasks
    goal_interface: navigate_to_pose         # Nav2's action (its answers feed the navigator), or goal_pose (a topic)
    navigate_to_pose_action: navigate_to_pose
    behavior_tree: ""                        # Nav2's behavior tree for our goals (empty: its default)
    find_object_action: find_object          # the srgnav_msgs/FindObject action served
    # operation
    lifecycle: false                         # true: start unconfigured, as a managed node (Nav2's lifecycle manager)
    # use_sim_time (false): ROS time from /clock, as on every ROS 2 node. Not set here, so that a
    # launch file's SetParameter('use_sim_time', True) reaches the node (rcl lets a later file win)
    diagnostics_period: 1.0                  # /diagnostics every this many seconds
    pose_timeout: 1.0
    keepalive_period: 2.0
    planner_frequency: 1.0                   # decisions a second without a detection frame (explore_lite's default); 0: only on frames
    progress_timeout: 30.0                   # no progress to a goal in this many seconds: give it up (explore_lite's default)
    # stopping at the target: only on verified evidence, seen again from within reach
    min_sightings: 0                         # frames a target instance must be detected in (0: the model's fit, else 2)
    min_viewpoints: 0                        # places 0.5 m apart it must be seen from (0: the model's fit, else 1)
    min_confidence_sum: 1.0                  # its detections' confidences added up (1 each when unknown)
    close_look_decisions: 0                  # decisions within reach of an unconfirmed instance before it is given up (0: the model's fit, else 3)
    # exploring the map (nav_msgs/OccupancyGrid) when no unexplored region is in view
    use_map: true                            # false: no map; the node answers SEARCHING and leaves exploring to its caller
    wait_for_map: false                      # true: a frame waits for a map as new as it (lockstep simulators)
    min_frontier_size: 0.75                  # metres (explore_lite's min_frontier_size)
    potential_scale: 3.0                     # frontier cost = resolution * (potential_scale * distance - gain_scale * cells)
    gain_scale: 1.0
    free_threshold: 25                       # map values <= this are free (map_server's free_thresh, in percent)
    occupied_threshold: 65                   # map values >= this are occupied
    publish_every_decision: false            # true: ~/subgoal after every frame (lockstep simulators, logging)
    # topics (relative names resolve in the node's namespace; remap with -r)
    detections_topic: detections
    pose_topic: pose
    target_topic: target
    goal_topic: goal_pose
    map_topic: map
