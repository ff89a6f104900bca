// Placeholder so the target has a source until the daemon lands; delete when adding files.
