// Placeholder so the target has a source until the simulator lands; delete when adding files.
