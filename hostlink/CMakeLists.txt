# PC side: DDS link with impairment, watchdog, offline checks, planner.
vigil_add_subdirectories(link watchdog planner check scenario viewer)
