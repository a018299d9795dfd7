# Debian ships OpenCVConfig.cmake only in the 240-package libopencv-dev; the ml module needs just
# libopencv-ml-dev and libopencv-core-dev, so find those two directly.
find_path(OpenCVml_INCLUDE_DIR opencv2/ml.hpp PATH_SUFFIXES opencv4)
find_library(OpenCVml_CORE_LIBRARY opencv_core)
find_library(OpenCVml_ML_LIBRARY opencv_ml)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVml
  REQUIRED_VARS OpenCVml_INCLUDE_DIR OpenCVml_CORE_LIBRARY OpenCVml_ML_LIBRARY)
if(OpenCVml_FOUND AND NOT TARGET OpenCV::ml)
  add_library(OpenCV::core UNKNOWN IMPORTED)
  set_target_properties(OpenCV::core PROPERTIES IMPORTED_LOCATION "${OpenCVml_CORE_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${OpenCVml_INCLUDE_DIR}")
  add_library(OpenCV::ml UNKNOWN IMPORTED)
  set_target_properties(OpenCV::ml PROPERTIES IMPORTED_LOCATION "${OpenCVml_ML_LIBRARY}"
    INTERFACE_LINK_LIBRARIES OpenCV::core)
endif()
