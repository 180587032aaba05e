# End-to-end tests in podman containers (label "containers"): deploy/containers/build-images.sh and
# fleet.sh, one fleet (ground + 2 vehicles) brought up once (fixture) and driven through the
# scenarios in sequence: flights, packet loss, partition, vehicle kill, ground restart. Each test
# skips itself with the reason when podman cannot run containers here. Figures: containers/figures.txt.
add_executable(ama_test_check_flight check_flight.cpp)
target_link_libraries(ama_test_check_flight PRIVATE ama_discretizer nlohmann_json::nlohmann_json ama_warnings)
set_target_properties(ama_test_check_flight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# One fleet name and image tag per build tree, so that checkouts side by side do not collide.
string(MD5 ama_fleet_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${ama_fleet_hash}" 0 6 ama_fleet_hash)
set(ama_fleet_args ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/tests ${PROJECT_SOURCE_DIR}
    amat${ama_fleet_hash} t${ama_fleet_hash} ${CMAKE_BINARY_DIR}/containers)
set(ama_fleet_steps images up flights loss partition kill ground_restart stranger down)
set(previous "")
foreach(step IN LISTS ama_fleet_steps)
  add_test(NAME containers_${step} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fleet_test.sh ${step} ${ama_fleet_args})
  set_tests_properties(containers_${step} PROPERTIES LABELS containers SKIP_RETURN_CODE 77
                       RESOURCE_LOCK ama_podman_fleet TIMEOUT 600)
  if(previous)
    set_tests_properties(containers_${step} PROPERTIES DEPENDS containers_${previous})
  endif()
  set(previous ${step})
endforeach()
set_tests_properties(containers_images PROPERTIES FIXTURES_SETUP ama_images TIMEOUT 1200)
set_tests_properties(containers_up PROPERTIES FIXTURES_SETUP ama_fleet FIXTURES_REQUIRED ama_images)
set_tests_properties(containers_down PROPERTIES FIXTURES_CLEANUP ama_fleet)
foreach(step flights loss partition kill ground_restart stranger)
  set_tests_properties(containers_${step} PROPERTIES FIXTURES_REQUIRED ama_fleet)
endforeach()
foreach(tool ama_test_check_flight)
  add_dependencies(${tool} ama-ground ama-onboard ama-sim)
endforeach()

# The hardened systemd unit for a real vehicle, checked by systemd-analyze when it is there.
add_test(NAME systemd_unit_verify COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/systemd/verify.sh)
set_tests_properties(systemd_unit_verify PROPERTIES LABELS deploy SKIP_RETURN_CODE 77 TIMEOUT 60)

# The flight-record checker itself, on hand-made records (no containers needed).
add_test(NAME check_flight_records COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_flight_test.sh
         ${CMAKE_BINARY_DIR}/tests ${PROJECT_SOURCE_DIR})
set_tests_properties(check_flight_records PROPERTIES LABELS deploy TIMEOUT 60)
