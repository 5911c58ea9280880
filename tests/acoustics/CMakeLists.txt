shoal_add_test(acoustics_test LABEL unit
  SOURCES formulas_test.cpp channel_test.cpp dat_test.cpp config_test.cpp
  DEPS shoal_acoustics shoal_acoustics_config)
