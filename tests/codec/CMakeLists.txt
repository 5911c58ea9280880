# codec/: one test per source file.
shoal_add_test(codec_acoustic_test LABEL unit SOURCES acoustic_test.cpp DEPS shoal_codec)
shoal_add_test(codec_vehicle_state_test LABEL unit SOURCES vehicle_state_test.cpp DEPS shoal_codec)
