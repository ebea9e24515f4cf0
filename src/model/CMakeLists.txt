file(GLOB MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
orosim_library(orosim_model SOURCES ${MODEL_SOURCES} PUBLIC orosim_fem orosim_bodies orosim_muscles orosim_airway orosim_core PRIVATE CGAL::CGAL)
