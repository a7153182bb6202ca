# PC side: DDS link (with its fault seam), watchdog, offline checks, planner, viewer; the
# scenario runner and the watchdog's link-impairment build (harness).
add_subdirectory(link)
add_subdirectory(watchdog)
add_subdirectory(planner)
add_subdirectory(scenario)
add_subdirectory(check)
add_subdirectory(viewer)
