# Cell loading (URDF via urdfdom, SRDF via tinyxml2), the cell's collision scene
# (scene_from_cell: the bridge to the geometry engine) and the reference cell files.
find_package(tinyxml2 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(vigil_cell STATIC
  src/cell_model.cpp
  src/fingerprint.cpp
  src/scene_from_cell.cpp
)
add_library(vigil::cell ALIAS vigil_cell)
target_include_directories(vigil_cell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vigil_cell SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(vigil_cell PUBLIC vigil::geometry vigil::kinematics PRIVATE ${urdfdom_LIBRARIES} tinyxml2::tinyxml2 yaml-cpp OpenSSL::Crypto)
vigil_target_defaults(vigil_cell)

# Generator of the reference cell meshes (not needed at run time; the STL files are committed).
add_executable(vigil-cellgen
  tools/cellgen.cpp
)
vigil_target_defaults(vigil-cellgen)

# The build tree mirrors the install layout (docs/install.md, "Data folder"): the reference cell
# is build/share/vigil/cell/reference, a link to this folder so that edits show at once.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/vigil/cell)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/reference ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/vigil/cell/reference
     SYMBOLIC)
install(DIRECTORY reference/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vigil/cell/reference)
