# shoal sweep: the pure parts (statistics, scenario paths, the campaign
# file and its errors, results from summaries) and real campaigns of a few
# short embedded missions through the `shoal` binary (resume, shards
# through xargs -P 2, Ctrl-C, bad input).
shoal_add_test(sweep_unit_test LABEL unit SOURCES sweep_unit_test.cpp DEPS shoal_sweep_core shoal_launcher)
shoal_add_test(sweep_campaign_test LABEL integration TIMEOUT 300 SOURCES sweep_campaign_test.cpp DEPS shoal_sweep_core)
add_dependencies(sweep_campaign_test shoal shoal-controller)
shoal_add_test(sweep_distributed_test LABEL integration NETNS TIMEOUT 300 SOURCES sweep_distributed_test.cpp DEPS shoal_sweep_core)
add_dependencies(sweep_distributed_test shoal shoal-controller shoal-vehicle shoal-acoustics shoal-environment shoal-orchestrator)
