# Tagged-MRI motion processing: displacement algebra, regularisation, control points (see
# DESIGN.md), HARP on tagged slices and the SPAMM tagging forward model (OpenCV).
file(GLOB MOTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(MOTION_SOURCES)
  orosim_library(orosim_motion SOURCES ${MOTION_SOURCES} PUBLIC orosim_core PRIVATE ${OpenCV_LIBS})
  target_include_directories(orosim_motion SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
