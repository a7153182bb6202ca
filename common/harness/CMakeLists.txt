# Harness libraries shared by both processes (docs/architecture.md, "Product and harness").
add_subdirectory(alloc)
add_subdirectory(impairment)
