file(GLOB FEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
orosim_library(orosim_fem SOURCES ${FEM_SOURCES} PUBLIC orosim_core SuiteSparse::CHOLMOD SuiteSparse::UMFPACK)
# CHOLMOD's supernodal factorisation uses OpenMP: linking it lets LinearSolver cap the
# team size (see linear_solver.h).
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(orosim_fem PRIVATE OpenMP::OpenMP_CXX)
  # The -fopenmp that comes with it must not make Eigen spawn teams of its own.
  target_compile_definitions(orosim_fem PRIVATE EIGEN_DONT_PARALLELIZE)
endif()
