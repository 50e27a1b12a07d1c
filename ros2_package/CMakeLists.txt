# The srgnav package for colcon: builds srgnav_node with cargo from the crate at the repository's
# root (as launch_scripts/build_node.sh does: no burn, no CLI) and installs it where `ros2 run`
# looks, with the launch file, the parameters and the shipped model where `ros2 launch` and the
# launch file look. It lives beside msg/srgnav_msgs rather than at the root because colcon does
# not look for packages inside a package.
cmake_minimum_required(VERSION 3.18)  # find_program(... REQUIRED)
project(srgnav NONE)
find_package(ament_cmake REQUIRED)

get_filename_component(CRATE "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
# cargo's own CARGO_TARGET_DIR when set at configure time (a shared build cache: only the srgnav
# crate is compiled again; cargo leaves this build's srgnav_node in its release/, as any build
# does), else one in colcon's build tree
if(DEFINED ENV{CARGO_TARGET_DIR} AND NOT "$ENV{CARGO_TARGET_DIR}" STREQUAL "")
  set(CARGO_TARGET "$ENV{CARGO_TARGET_DIR}")
else()
  set(CARGO_TARGET "${CMAKE_CURRENT_BINARY_DIR}/cargo")
endif()
find_program(CARGO cargo REQUIRED HINTS "$ENV{HOME}/.cargo/bin")
# copied out of the target dir at once, so that what is installed is this build's even when
# another build in a shared target dir replaces its release/srgnav_node afterwards
set(NODE "${CMAKE_CURRENT_BINARY_DIR}/bin/srgnav_node")
add_custom_target(srgnav_node ALL
  COMMAND "${CARGO}" build --release --locked --no-default-features --features ros --bin srgnav_node
          --manifest-path "${CRATE}/Cargo.toml" --target-dir "${CARGO_TARGET}"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/bin"
  COMMAND "${CMAKE_COMMAND}" -E copy "${CARGO_TARGET}/release/srgnav_node" "${NODE}"
  COMMENT "cargo build srgnav_node"
  VERBATIM)

install(PROGRAMS "${NODE}" DESTINATION lib/${PROJECT_NAME})
install(FILES "${CRATE}/launch_scripts/srgnav.launch.py" DESTINATION share/${PROJECT_NAME}/launch)
install(DIRECTORY "${CRATE}/config/" DESTINATION share/${PROJECT_NAME}/config)
install(FILES "${CRATE}/models/default_model.json" DESTINATION share/${PROJECT_NAME}/models)
ament_package()
