file(GLOB INVERSE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
orosim_library(orosim_inverse SOURCES ${INVERSE_SOURCES} PUBLIC orosim_model orosim_core orosim::ipopt)
