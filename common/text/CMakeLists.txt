# Text formats the tools read and write beside the protocol: the CSV traces (header + rows,
# read by vigil-view --replay and the scenario runner) and HTML/URL escaping for the pages they
# write (vigil-view's run list, the battery page).
add_library(vigil_text STATIC
  src/csv.cpp
  src/html.cpp
)
add_library(vigil::text ALIAS vigil_text)
target_include_directories(vigil_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_text PUBLIC vigil::core)
vigil_target_defaults(vigil_text)
