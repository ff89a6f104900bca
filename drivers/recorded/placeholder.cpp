// Placeholder so the target has a source until the readers land; delete when adding files.
