# The LBR iiwa model (physics.md §6): forward kinematics, grasp rotation, joint limits. Pure Eigen,
# shared by the FRI driver, estimation and the simulator without dragging estimation's libraries in.
palpa_add_component(NAME palpa_robot DIR ${CMAKE_CURRENT_SOURCE_DIR} LINKS palpa_common Eigen3::Eigen)
