# libFuzzer targets for the text/binary parsers in src/core (configure with
# CC=clang CXX=clang++ -DOROSIM_BUILD_FUZZ=ON). The parsers and what they use are compiled
# again here with the sanitizers, so the ordinary orosim_core stays uninstrumented.
# All: scripts/fuzz.  One: build-fuzz/bin/fuzz_obj -runs=20000 -seed=1 WORKDIR tests/fuzz/corpus/obj
# (libFuzzer adds new inputs to the first directory: keep the checked-in corpus second).
# `ctest -L fuzz` (when tests are enabled) replays every checked-in corpus once.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OROSIM_BUILD_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()

set(OROSIM_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined)
set(core ${CMAKE_SOURCE_DIR}/src/core)
add_library(orosim_fuzz_core STATIC
  ${core}/error.cpp ${core}/mesh.cpp ${core}/element_shape.cpp ${core}/text_input.cpp
  ${core}/atomic_file.cpp ${core}/io_surface.cpp ${core}/io_surface_ply.cpp ${core}/io_vtk.cpp
  ${core}/io_vtu.cpp ${core}/io_tetgen.cpp ${core}/csv.cpp ${core}/nifti.cpp ${core}/model_file.cpp ${core}/json_text.cpp
  ${CMAKE_SOURCE_DIR}/src/template/params.cpp)
target_include_directories(orosim_fuzz_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(orosim_fuzz_core PUBLIC -fsanitize=fuzzer-no-link,address,undefined
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
target_link_libraries(orosim_fuzz_core PUBLIC Eigen3::Eigen ZLIB::ZLIB nlohmann_json::nlohmann_json)

set(OROSIM_FUZZ_TARGETS obj stl ply off vtk_legacy vtu tetgen_node tetgen_ele csv nifti model)
add_custom_target(orosim_fuzzers)  # all of them (scripts/fuzz builds this)
foreach(t ${OROSIM_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE orosim_fuzz_core)
  target_link_options(fuzz_${t} PRIVATE ${OROSIM_FUZZ_SANITIZERS})
  add_dependencies(orosim_fuzzers fuzz_${t})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  if(EXISTS ${corpus})
    add_test(NAME fuzz_${t}_corpus COMMAND fuzz_${t} -runs=0 ${corpus})
    set_tests_properties(fuzz_${t}_corpus PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
endforeach()
