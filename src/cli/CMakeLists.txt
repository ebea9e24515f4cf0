file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(orosim ${CLI_SOURCES})
target_link_libraries(orosim PRIVATE orosim_phantom orosim_registration orosim_motion orosim_inverse orosim_model orosim_airway orosim_fem orosim_template orosim_acoustics orosim_run orosim_core CLI11::CLI11 opencv_core)
