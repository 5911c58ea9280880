# codec/: the one conversion between each LCM message and the in-process
# struct(s) it carries (shoal/codec/). LCM on one side, the LCM-free cores'
# value types on the other: the cores stay free of LCM, the nodes use these.
shoal_add_library(shoal_codec
  SOURCES src/acoustic.cpp src/vehicle_state.cpp
  DEPS shoal_world shoal_lcmtypes)
