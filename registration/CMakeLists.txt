# Registration of the template to a speaker: CPD, ICP + ASAP, anatomy transfer, mesh repair.
file(GLOB REGISTRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(REGISTRATION_SOURCES)
  orosim_library(orosim_registration SOURCES ${REGISTRATION_SOURCES} PUBLIC orosim_core)
endif()
