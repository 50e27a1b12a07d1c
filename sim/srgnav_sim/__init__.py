"""srgnav's mock world: ObjectNav episodes over ROS 2 against srgnav_node (see `python -m srgnav_sim --help`)."""
