# The fingertip codec and calibration use Eigen (fixed-size wrench and calibration matrices).
target_link_libraries(palpa_tactile PUBLIC Eigen3::Eigen)
