# Ground truth of the emulator (unit) and an end-to-end subset of the scenario battery
# (label scenario: real processes, real DDS on loopback; the full battery is ./vigil scenarios).
if(TARGET vigil::sim AND TARGET vigil_sim_alloc_hook AND TARGET vigil::geometry
   AND EXISTS ${VIGIL_SOURCE_DIR}/sim_controller/src/ground_truth.cpp)
  vigil_add_test(NAME test_ground_truth LABEL unit
    SOURCES test_ground_truth.cpp $<TARGET_OBJECTS:vigil_sim_alloc_hook>
    LIBS vigil::sim vigil::geometry vigil::cell)
endif()

if(TARGET vigil::scenario AND TARGET vigil-scenario)
  vigil_add_test(NAME test_scenario_battery LABEL scenario TIMEOUT 400
    SOURCES test_battery_subset.cpp
    LIBS vigil::scenario)
  add_dependencies(test_scenario_battery vigil-scenario)
  foreach(exe vigil-controller vigil-watchdog)
    if(TARGET ${exe})
      add_dependencies(test_scenario_battery ${exe})
    endif()
  endforeach()
endif()
