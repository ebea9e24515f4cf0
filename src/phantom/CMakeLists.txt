# Virtual speakers: morphed anatomy, ground-truth simulation, MRI-like sampling.
file(GLOB PHANTOM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
orosim_library(orosim_phantom SOURCES ${PHANTOM_SOURCES} PUBLIC orosim_model orosim_airway orosim_template orosim_motion orosim_core)
