# PC side: DDS link with impairment, watchdog, offline checks, planner, viewer; the scenario
# runner (harness).
add_subdirectory(link)
add_subdirectory(watchdog)
add_subdirectory(planner)
add_subdirectory(scenario)
add_subdirectory(check)
add_subdirectory(viewer)
