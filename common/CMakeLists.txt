# Shared by controller and PC: core types, kinematics, cell, geometry, motion, config, wire, rt.
vigil_add_subdirectories(core kinematics cell geometry motion config params wire rt)
