cmake_minimum_required(VERSION 3.16)
project(tribo_rig CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# The hot loops are written for the compiler to vectorise; -march=native lets it use this machine's
# SIMD. Results are bit-for-bit reproducible on one machine and one build.
option(TRIBO_NATIVE "Optimise for the build machine's CPU" ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(TRIBO_NATIVE)
  add_compile_options(-march=native)
endif()
# sqrt without errno: the library never reads errno, and the errno branch keeps sqrt out of SIMD loops
add_compile_options(-fno-math-errno -Wall -Wextra -Wno-unused-parameter)
# calls within the core's shared library bind inside it (no PLT): the contact loops call their helpers
# at every contact of every step, and this lets the compiler inline them
add_compile_options(-fno-semantic-interposition)

find_package(catkin REQUIRED COMPONENTS
  roscpp rosbag std_msgs geometry_msgs sensor_msgs visualization_msgs rosgraph_msgs std_srvs tf2_ros
  diagnostic_updater diagnostic_msgs message_generation)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
# the tools' Python package, src/tribo_tools (setup.py), before the messages' Python package is made
catkin_python_setup()

add_message_files(FILES
  ParticleStates.msg ShakerDrive.msg ShakerState.msg BedCharge.msg ElectrometerReading.msg
  ContactTypeStats.msg CollisionStats.msg)
add_service_files(FILES SetDrive.srv Measure.srv SaveCheckpoint.srv RenderSnapshot.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

# the rig on loopback by default (README "Network"): the environment hook sets ROS_IP and preloads
# libtribo_loopback, which keeps every server socket of the rig's processes on 127.0.0.1
set(TRIBO_LOOPBACK_LIBRARY ${CATKIN_DEVEL_PREFIX}/lib/libtribo_loopback.so)
catkin_add_env_hooks(50.tribo_rig_network SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)

catkin_package(CATKIN_DEPENDS message_runtime roscpp rosbag std_msgs geometry_msgs sensor_msgs
               visualization_msgs rosgraph_msgs std_srvs tf2_ros diagnostic_updater diagnostic_msgs)

# --- the physics core: no ROS -------------------------------------------------------------------
add_library(tribo_core
  src/core/contact_law.cpp
  src/core/shaker.cpp
  src/core/config.cpp
  src/core/config_schema.cpp
  src/core/config_text.cpp
  src/core/neighbour_list.cpp
  src/core/dem.cpp
  src/core/block_stepper.cpp
  src/core/dem_state.cpp
  src/core/bed.cpp
  src/core/field.cpp
  src/core/direct_sum.cpp
  src/core/near_field.cpp
  src/core/helper_thread.cpp
  src/core/cell_grid.cpp
  src/core/charge_exchange.cpp
  src/core/lammps_data.cpp
  src/core/step_guard.cpp
  src/core/checkpoint_file.cpp
  src/core/applied_field.cpp
  src/core/collision_window.cpp
  src/core/electrometer.cpp
  src/core/shaker_controller.cpp)
target_include_directories(tribo_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tribo_core PUBLIC yaml-cpp Threads::Threads)

# --- ROS shells: message conversion, the rig's outputs; the headless runner --------------------------
add_library(tribo_ros_io src/ros/msg_conversion.cpp src/ros/rig_outputs.cpp)
target_include_directories(tribo_ros_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${catkin_INCLUDE_DIRS})
target_link_libraries(tribo_ros_io PUBLIC tribo_core ${catkin_LIBRARIES})
target_compile_definitions(tribo_ros_io PUBLIC TRIBO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(tribo_ros_io ${PROJECT_NAME}_generate_messages_cpp)

add_library(tribo_loopback SHARED src/ros/loopback_bind.cpp)
target_link_libraries(tribo_loopback ${CMAKE_DL_LIBS})

# the C++ tools' command lines (options, values, --set KEY=VALUE)
add_library(tribo_cli src/tools/cli.cpp)
target_link_libraries(tribo_cli PUBLIC tribo_core)

add_executable(tribo_run src/tools/tribo_run.cpp src/tools/experiment.cpp src/tools/run_checkpoint.cpp)
target_link_libraries(tribo_run tribo_ros_io tribo_cli)

# the configuration's generated files from its schema (scripts/generate_config_docs)
add_executable(tribo_config src/tools/tribo_config.cpp)
target_link_libraries(tribo_config tribo_cli)

# --- the nodes (docs/rig.md): thin shells over the core and the shared outputs --------------------------
add_library(tribo_node_config src/ros/node_config.cpp)  # parameters through the core's checks
target_link_libraries(tribo_node_config tribo_ros_io)
foreach(node simulator shaker electrometer)
  add_executable(${node} src/nodes/${node}_node.cpp)
  target_link_libraries(${node} tribo_node_config)
endforeach()

# --- snapshots (OSMesa, no ROS) -------------------------------------------------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(RENDER_DEPS REQUIRED IMPORTED_TARGET osmesa freetype2 libpng)
add_library(tribo_render src/render/snapshot.cpp)
target_include_directories(tribo_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(Eigen3 REQUIRED NO_MODULE)  # the camera's vector algebra (docs/layout.md: where Eigen serves)
target_link_libraries(tribo_render PUBLIC PkgConfig::RENDER_DEPS Eigen3::Eigen)

add_executable(snapshot src/nodes/snapshot_node.cpp)
target_link_libraries(snapshot tribo_node_config tribo_render)

add_executable(tribo_snapshot src/tools/tribo_snapshot.cpp)
target_link_libraries(tribo_snapshot tribo_render tribo_ros_io)

add_executable(tribo_bench src/tools/tribo_bench.cpp)
target_link_libraries(tribo_bench tribo_cli)
target_compile_definitions(tribo_bench PRIVATE TRIBO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(tribo_collide src/tools/tribo_collide.cpp)
target_link_libraries(tribo_collide tribo_cli)
target_compile_definitions(tribo_collide PRIVATE TRIBO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

install(TARGETS tribo_run tribo_bench tribo_collide tribo_config RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# --- the study's tools (Python on rosbag, numpy, scipy, matplotlib): analysis, sweeps, calibration ---
# catkin_install_python also leaves a relay in build/devel/lib/tribo_rig, beside tribo_run
catkin_install_python(PROGRAMS src/tools/tribo_analyze src/tools/tribo_sweep src/tools/tribo_calibrate src/nodes/pour
                      DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# --- tests: ctest runs them; scripts/test reports its status -------------------------------------
option(TRIBO_TESTS "Build the test suite" ON)
if(TRIBO_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB CORE_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test/core/*_test.cpp)
  add_executable(test_core ${CORE_TESTS})
  target_link_libraries(test_core tribo_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_core PRIVATE TRIBO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

  file(GLOB TOOL_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test/tools/*_test.cpp)
  add_executable(test_tools ${TOOL_TESTS})
  target_link_libraries(test_tools tribo_ros_io GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_tools PRIVATE TRIBO_RUN_BIN="$<TARGET_FILE:tribo_run>"
                             TRIBO_SNAPSHOT_BIN="$<TARGET_FILE:tribo_snapshot>"
                             TRIBO_COLLIDE_BIN="$<TARGET_FILE:tribo_collide>"
                             TRIBO_BENCH_BIN="$<TARGET_FILE:tribo_bench>"
                             TRIBO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(test_tools tribo_run tribo_snapshot tribo_collide tribo_bench)
  gtest_discover_tests(test_tools DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

  add_executable(test_render test/render/snapshot_test.cpp)
  target_link_libraries(test_render tribo_render GTest::gtest GTest::gtest_main)
  gtest_discover_tests(test_render DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  # the nodes: rostest (its own master) through the devel space's environment; one at a time, since
  # each starts a master and a rig. rviz's under Xvfb with Mesa's software GL.
  set(TRIBO_ENV ${CATKIN_DEVEL_PREFIX}/env.sh)
  set(TRIBO_TEST_ENV "PATH=/usr/bin:/bin:$ENV{PATH}" "ROS_HOME=${CMAKE_BINARY_DIR}/ros_home"
      "TRIBO_SCREENSHOT=${CMAKE_BINARY_DIR}/rviz_screenshot.png")
  # the load of load.test: a roscpp client (a rospy one cannot hold 1 kHz of service calls on two cores)
  add_executable(load_client test/ros/load_client.cpp)
  target_include_directories(load_client PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(load_client ${catkin_LIBRARIES})
  add_dependencies(load_client ${PROJECT_NAME}_generate_messages_cpp)
  foreach(t rig_nodes params replay same_results snapshot services network load)
    add_test(NAME rostest_${t} COMMAND ${TRIBO_ENV} rostest tribo_rig ${t}.test)
    set_tests_properties(rostest_${t} PROPERTIES RUN_SERIAL TRUE TIMEOUT 600 ENVIRONMENT "${TRIBO_TEST_ENV}")
  endforeach()
  add_test(NAME rostest_rviz_screenshot
           COMMAND xvfb-run -a -s "-screen 0 1280x800x24" ${TRIBO_ENV} rostest tribo_rig rviz.test)
  set_tests_properties(rostest_rviz_screenshot PROPERTIES RUN_SERIAL TRUE TIMEOUT 600
                       ENVIRONMENT "${TRIBO_TEST_ENV};LIBGL_ALWAYS_SOFTWARE=1")
  # docs/model.md §2 is LAMMPS's granular law: the same collisions in both codes (scripts/collisions.py,
  # LAMMPS with scripts/lammps/vibrated_bed.in's contact lines rewritten to that law) agree to 1e-3;
  # tribo_tools.lammps from the devel space, like the study's tools below
  add_test(NAME peer_collisions COMMAND ${TRIBO_ENV} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/collisions.py)
  set_tests_properties(peer_collisions PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PATH=/usr/bin:/bin:$ENV{PATH};TRIBO_BIN=${CATKIN_DEVEL_PREFIX}/lib/tribo_rig")
  # the same collisions on the block stepper's active list (docs/physics.md, "Block time steps"; two beads
  # are the whole bed: a dense plan would step them as the fixed stepper does)
  add_test(NAME peer_collisions_block COMMAND ${TRIBO_ENV} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/collisions.py
           --ours-set integration.stepper=block --ours-set integration.block_dense_share=0)
  set_tests_properties(peer_collisions_block PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PATH=/usr/bin:/bin:$ENV{PATH};TRIBO_BIN=${CATKIN_DEVEL_PREFIX}/lib/tribo_rig")
  # the two steppers on those collisions, from one pre-contact state (the fixed path's a few steps before
  # the first contact): outcomes within 1e-12 of the impact speed
  add_test(NAME stepper_collisions COMMAND ${TRIBO_ENV} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/collisions.py
           --steppers)
  set_tests_properties(stepper_collisions PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PATH=/usr/bin:/bin:$ENV{PATH};TRIBO_BIN=${CATKIN_DEVEL_PREFIX}/lib/tribo_rig")
  # the study's tools (test/tools/*_test.py, Python unittest in the devel space): one ctest case per class
  set(TRIBO_STUDY_TESTS
      analysis_test.FitTest analysis_test.PourProtocolTest analysis_test.SimulatedBagTest analysis_test.JoinAndFailureTest
      analysis_test.BadInputTest
      sweep_test.ResumeTest sweep_test.SlurmTest calibration_test.CalibrationTest pour_test.PourRecordingTest
      standalone_test.StandaloneTest build_lock_test.BuildLockTest
      lammps_test.LammpsFilesTest lammps_test.RigValuesTest lammps_test.PeerInputTest lammps_test.HeldBedTest
      lammps_test.ChargedBedTest lammps_test.CrosscheckReportTest stepper_check_test.AgainstTest
      stepper_check_test.PartsTest
      stepper_check_test.SteadyFromTest)
  foreach(t ${TRIBO_STUDY_TESTS})
    add_test(NAME study_${t} COMMAND ${TRIBO_ENV} /usr/bin/python3 -m unittest -v ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test/tools)
    set_tests_properties(study_${t} PROPERTIES TIMEOUT 900
                         ENVIRONMENT "PATH=/usr/bin:/bin:$ENV{PATH};TRIBO_BIN=${CATKIN_DEVEL_PREFIX}/lib/tribo_rig")
  endforeach()
  # the fuzz targets (test/fuzz, clang with ASan + UBSan), a short budget each; scripts/fuzz runs longer
  add_test(NAME fuzz_short COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fuzz --seconds 15 --seed 1)
  set_tests_properties(fuzz_short PROPERTIES RUN_SERIAL TRUE TIMEOUT 900)

  # the pour protocol recorded with rig.launch (a master of its own, so one at a time like the rostests)
  set_tests_properties(study_pour_test.PourRecordingTest PROPERTIES RUN_SERIAL TRUE)
  # every launch file passes roslaunch's check (catkin registers each with ctest too)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch/rig.launch)
  roslaunch_add_file_check(launch/replay.launch bag:=replay.bag)
endif()
