include(GoogleTest)
# One GoogleTest binary per folder; every test gets its folder's label and a timeout.
function(orosim_test_suite label)
  # (One label per suite: gtest_discover_tests splits a list-valued property into further
  # property/value pairs.)
  cmake_parse_arguments(T "" "TIMEOUT;FIXTURE" "LIBS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${label}/*.cpp)
  if(NOT SRC)
    return()
  endif()
  set(T_FIXTURE_PROPERTY "")
  if(T_FIXTURE)
    set(T_FIXTURE_PROPERTY FIXTURES_REQUIRED ${T_FIXTURE})
  endif()
  add_executable(orosim_${label}_tests ${SRC})
  target_link_libraries(orosim_${label}_tests PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(orosim_${label}_tests PRIVATE
    OROSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" OROSIM_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(orosim_${label}_tests
    PROPERTIES LABELS ${label} TIMEOUT ${T_TIMEOUT} ${T_FIXTURE_PROPERTY}
    DISCOVERY_TIMEOUT 60)
endfunction()

orosim_test_suite(core LIBS orosim_core)
orosim_test_suite(template LIBS orosim_template)
orosim_test_suite(fem LIBS orosim_fem orosim_template)
orosim_test_suite(muscles LIBS orosim_muscles)
orosim_test_suite(acoustics LIBS orosim_acoustics)
orosim_test_suite(airway LIBS orosim_airway orosim_acoustics orosim_template CGAL::CGAL)
orosim_test_suite(bodies LIBS orosim_muscles orosim_bodies orosim_fem orosim_template)
orosim_test_suite(model LIBS orosim_model orosim_template TIMEOUT 600)
orosim_test_suite(inverse LIBS orosim_inverse)
orosim_test_suite(motion LIBS orosim_motion)
orosim_test_suite(registration LIBS orosim_registration orosim_template orosim_model orosim_phantom)
orosim_test_suite(phantom LIBS orosim_phantom orosim_fem TIMEOUT 900)
orosim_test_suite(run LIBS orosim_run)
orosim_test_suite(diagnose LIBS orosim_diagnose)
orosim_test_suite(cli LIBS orosim_core nlohmann_json::nlohmann_json)
orosim_test_suite(integration LIBS orosim_phantom orosim_core TIMEOUT 900)
if(TARGET orosim_integration_tests)
  add_dependencies(orosim_integration_tests orosim)
endif()
# orosim run end to end (issue: under a TIMEOUT of 3 minutes each), on a mini phantom the
# fixture makes once.
orosim_test_suite(pipeline LIBS orosim_phantom orosim_acoustics orosim_core TIMEOUT 180 FIXTURE pipeline_mini)
if(TARGET orosim_pipeline_tests)
  add_dependencies(orosim_pipeline_tests orosim)
  add_test(NAME pipeline_mini_phantom
           COMMAND ${CMAKE_COMMAND} -E env OPENBLAS_NUM_THREADS=1 $<TARGET_FILE:orosim> -q phantom --preset mini --no-cine
                   --no-tagged --out /tmp/orosim_pipeline_mini)
  add_test(NAME pipeline_coarse_template
           COMMAND $<TARGET_FILE:orosim> -q template --params ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/coarse_template.json
                   --out /tmp/orosim_pipeline_template)
  set_tests_properties(pipeline_mini_phantom pipeline_coarse_template PROPERTIES FIXTURES_SETUP pipeline_mini TIMEOUT 600
                       LABELS pipeline)
endif()
if(TARGET orosim_cli_tests)
  add_dependencies(orosim_cli_tests orosim)
endif()
# The report in a real headless browser (chromium): a helper writes the fixture's pages and
# checks chromium's dumped DOM and console log; OROSIM_NO_BROWSER=1 skips (exit 77).
if(TARGET orosim_run_tests)
  add_executable(orosim_report_browser_check run/browser/report_browser_check.cpp run/report_fixture.cpp run/html_check.cpp)
  target_link_libraries(orosim_report_browser_check PRIVATE orosim_run)
  add_test(NAME run.browser_report
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run/browser_report.sh $<TARGET_FILE:orosim_report_browser_check>
            ${CMAKE_CURRENT_BINARY_DIR}/browser_report)
  set_tests_properties(run.browser_report PROPERTIES LABELS "run;browser" TIMEOUT 240 SKIP_RETURN_CODE 77)
endif()
# A real run's report in the browser: orosim run on the mini phantom with the coarse template,
# then its report.html against its results.json.
if(TARGET orosim_run_tests AND TARGET orosim_pipeline_tests)
  add_test(NAME pipeline_mini_run
           COMMAND ${CMAKE_COMMAND} -E env OPENBLAS_NUM_THREADS=1 $<TARGET_FILE:orosim> -q run --speaker /tmp/orosim_pipeline_mini
                   --template /tmp/orosim_pipeline_template --out ${CMAKE_CURRENT_BINARY_DIR}/pipeline_mini_run)
  set_tests_properties(pipeline_mini_run PROPERTIES FIXTURES_REQUIRED pipeline_mini FIXTURES_SETUP pipeline_run TIMEOUT 300
                       LABELS pipeline)
  add_test(NAME pipeline.browser_real_report
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run/browser_report.sh $<TARGET_FILE:orosim_report_browser_check>
            ${CMAKE_CURRENT_BINARY_DIR}/browser_real_report ${CMAKE_CURRENT_BINARY_DIR}/pipeline_mini_run)
  set_tests_properties(pipeline.browser_real_report PROPERTIES FIXTURES_REQUIRED pipeline_run LABELS browser TIMEOUT 240
                       SKIP_RETURN_CODE 77)
endif()
