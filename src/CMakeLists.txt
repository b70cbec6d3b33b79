set(paper_scenario_source ${CMAKE_CURRENT_BINARY_DIR}/paper_scenario_text.cpp)
add_custom_command(
  OUTPUT ${paper_scenario_source}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/scenarios/paper.toml
          -DOUTPUT=${paper_scenario_source} -DNAMESPACE=legsync::detail -DSYMBOL=kPaperScenarioText
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/paper.toml ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding scenarios/paper.toml")

# toml++ as Debian ships it, a shared library; for the fuzzers (fuzz/), header-only, so that
# its parser is instrumented (coverage and sanitizers) with the reader around it.
if(LEGSYNC_BUILD_FUZZERS)
  add_library(legsync_toml_header_only INTERFACE)
  target_include_directories(legsync_toml_header_only SYSTEM INTERFACE
                             $<TARGET_PROPERTY:tomlplusplus::tomlplusplus,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_definitions(legsync_toml_header_only INTERFACE TOML_HEADER_ONLY=1)
  set(legsync_toml $<BUILD_INTERFACE:legsync_toml_header_only>)
else()
  set(legsync_toml tomlplusplus::tomlplusplus)
endif()

add_library(legsync
  model/leg_model.cpp
  model/joint_trig.cpp
  trajectory/circle.cpp
  trajectory/master_trajectory.cpp
  trajectory/recording.cpp
  trajectory/recorded.cpp
  control/sliding_mode.cpp
  control/gain_design.cpp
  control/controller.cpp
  scenario/scenario.cpp
  sim/integration_error.cpp
  sim/closed_loop.cpp
  sim/closed_loop_jacobian.cpp
  sim/simulate.cpp
  sim/large_page_allocator.cpp
  sim/shared_trajectory.cpp
  sim/sampled_simulation.cpp
  sim/sensitivity.cpp
  prosthesis/prosthesis_controller.cpp
  sim/stiffness.cpp
  realtime/controller_loop.cpp
  metrics/gait_metrics.cpp
  metrics/sync_metrics.cpp
  sync/period_estimator.cpp
  sync/delay_line.cpp
  io/toml_text.cpp
  io/scenario_reader.cpp
  io/paper_scenario.cpp
  io/atomic_file.cpp
  io/timeseries_csv.cpp
  io/timeseries_npy.cpp
  io/timeseries_files.cpp
  io/timeseries_rows.cpp
  io/gait_csv.cpp
  io/csv_table.cpp
  io/summary_json.cpp
  io/loop_summary_json.cpp
  plot/figures.cpp
  plot/gnuplot.cpp
  plot/jitter_histogram.cpp
  plot/sensitivity_figure.cpp
  sensing/random.cpp
  sensing/sensor.cpp
  sensing/levant_differentiator.cpp
  sensing/actuator.cpp
  sensing/watchdog.cpp
  plot/sweep_figures.cpp
  sweep/toml_keys.cpp
  sweep/sweep_spec.cpp
  sweep/sweep_cases.cpp
  sweep/case_result.cpp
  sweep/run_sweep.cpp
  ${paper_scenario_source})
add_library(legsync::legsync ALIAS legsync)
set_target_properties(legsync PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME legsync)
target_include_directories(legsync PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                   # the library's internal headers (io/scenario_document.hpp, sweep/...)
                                   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(legsync PUBLIC cxx_std_20)
target_link_libraries(legsync PUBLIC Eigen3::Eigen Threads::Threads
                              PRIVATE ${legsync_toml} nlohmann_json::nlohmann_json
                                      $<BUILD_INTERFACE:legsync_warnings>)
target_compile_definitions(legsync PRIVATE LEGSYNC_VERSION="${PROJECT_VERSION}")
# The sensor noise must be the same bits on every machine (include/legsync/sensing/random.hpp):
# no fused multiply-add where the source has a multiply and an add.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(sensing/random.cpp sensing/sensor.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
# The joints' sines and cosines through glibc's vector math library (model/joint_trig.cpp), on
# x86-64 with glibc: libmvec comes with libc6-dev. Without it (or with the option off), the
# scalar std::sin and std::cos.
option(LEGSYNC_USE_LIBMVEC "The joints' trigonometry through glibc's libmvec (x86-64)" ON)
find_library(LEGSYNC_LIBMVEC NAMES mvec)
if(LEGSYNC_USE_LIBMVEC AND LEGSYNC_LIBMVEC AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set_source_files_properties(model/joint_trig.cpp PROPERTIES COMPILE_DEFINITIONS LEGSYNC_HAVE_LIBMVEC)
  # By name, so that the installed package's consumers link -lmvec, not a build machine's path.
  target_link_libraries(legsync PRIVATE mvec)
  message(STATUS "legsync: joint trigonometry through libmvec (${LEGSYNC_LIBMVEC})")
else()
  message(STATUS "legsync: joint trigonometry through std::sin and std::cos")
endif()
install(TARGETS legsync EXPORT legsyncTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The C ABI (include/legsync/legsync_c.h): a shared library exporting only its C functions,
# with legsync (static) linked inside.
add_library(legsync_c SHARED c_api/legsync_c.cpp)
add_library(legsync::legsync_c ALIAS legsync_c)
set_target_properties(legsync_c PROPERTIES EXPORT_NAME legsync_c VERSION ${PROJECT_VERSION}
                                           SOVERSION ${PROJECT_VERSION_MAJOR} CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(legsync_c PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(legsync_c PRIVATE legsync $<BUILD_INTERFACE:legsync_warnings>)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  set(legsync_c_map ${CMAKE_CURRENT_SOURCE_DIR}/c_api/legsync_c.map)
  target_link_options(legsync_c PRIVATE "LINKER:--version-script=${legsync_c_map}")
  set_property(TARGET legsync_c APPEND PROPERTY LINK_DEPENDS ${legsync_c_map})
endif()
install(TARGETS legsync_c EXPORT legsyncTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
