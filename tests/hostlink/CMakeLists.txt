vigil_add_subdirectories(link watchdog planner check scenario)
