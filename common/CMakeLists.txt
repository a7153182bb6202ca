# Shared by controller and PC: core types, the protocol vocabulary, kinematics, cell, geometry, motion, config, wire, rt.
vigil_add_subdirectories(core protocol kinematics cell geometry motion config params wire rt)
