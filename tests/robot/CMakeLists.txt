# The LBR iiwa model (robot/): forward kinematics, the grasp rotation, the joint limits.
palpa_add_gtest(NAME robot_kinematics_test SOURCES kinematics_test.cpp LIBS palpa_robot)
