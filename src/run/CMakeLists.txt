file(GLOB RUN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
orosim_library(orosim_run SOURCES ${RUN_SOURCES} PUBLIC orosim_inverse orosim_core nlohmann_json::nlohmann_json)
