# orchestrator/: the participant client and node runtime (bottom layer, linked
# by every node) and the orchestrator core. The launcher (top layer) lives in
# orchestrator/launcher and is added after the components.
