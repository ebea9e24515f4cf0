# Benchmarks: whole-program timings that print ratios against baselines measured in the same
# run. Never run as tests.
add_executable(orosim_bench_fem bench_fem.cpp)
target_link_libraries(orosim_bench_fem PRIVATE orosim_fem orosim_template)
add_executable(orosim_bench_acoustics bench_acoustics.cpp)
target_link_libraries(orosim_bench_acoustics PRIVATE orosim_acoustics)
add_executable(orosim_bench_coupled bench_coupled.cpp)
target_link_libraries(orosim_bench_coupled PRIVATE orosim_model)
target_compile_definitions(orosim_bench_coupled PRIVATE OROSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(orosim_bench_inverse_qp bench_inverse_qp.cpp)
target_link_libraries(orosim_bench_inverse_qp PRIVATE orosim_inverse)
add_executable(orosim_bench_inverse bench_inverse.cpp)
target_link_libraries(orosim_bench_inverse PRIVATE orosim_inverse)
target_compile_definitions(orosim_bench_inverse PRIVATE OROSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
