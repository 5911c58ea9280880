# orchestrator/launcher: the shoal CLI (top layer).
