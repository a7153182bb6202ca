# Shared by controller and PC: core types, the protocol vocabulary, kinematics, cell, geometry,
# motion, config, params, the program language, text (CSV, HTML escaping), the servo model,
# wire, the link command line, rt; common/harness: the allocation hook and link impairment.
add_subdirectory(core)
add_subdirectory(protocol)
add_subdirectory(kinematics)
add_subdirectory(geometry)
add_subdirectory(cell)
add_subdirectory(motion)
add_subdirectory(config)
add_subdirectory(params)
add_subdirectory(program)
add_subdirectory(text)
add_subdirectory(servo)
add_subdirectory(wire)
add_subdirectory(harness)
add_subdirectory(link_options)
add_subdirectory(rt)
