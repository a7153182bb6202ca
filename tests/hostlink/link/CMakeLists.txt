vigil_add_test(NAME test_link_impairment LABEL unit
  SOURCES test_impairment.cpp test_sequence.cpp
  LIBS vigil::impairment vigil::link_options vigil::wire)
vigil_add_test(NAME test_link_dds LABEL unit
  SOURCES test_dds_layer.cpp test_codec.cpp test_codec_next.cpp test_codec_diagnostics.cpp
  LIBS vigil::wire vigil::link)
# The product's fault seam alone (no impairment linked); own binary for the allocation hook.
vigil_add_test(NAME test_link_faults LABEL unit
  SOURCES test_link_faults.cpp
  LIBS vigil::wire vigil::alloc_hook)
