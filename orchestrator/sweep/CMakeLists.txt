# orchestrator/sweep: Monte Carlo campaigns (`shoal sweep`, docs/SWEEP.md).
# shoal_sweep_core is pure (campaign file, scenario paths, statistics,
# results from summaries, figures through shoal_plot); shoal_sweep runs the
# missions (one forked `shoal run` per mission) and holds the CLI.
shoal_add_library(shoal_sweep_core
  SOURCES src/campaign.cpp src/scenario_path.cpp src/stats.cpp src/results.cpp src/figures.cpp
  DEPS shoal_runtime shoal_world shoal_plot)

shoal_add_library(shoal_sweep
  SOURCES src/sweep.cpp src/sweep_bench.cpp
  DEPS shoal_sweep_core shoal_launcher)
