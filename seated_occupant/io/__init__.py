"""Reading and writing files: output folders, target curves, bag recordings."""
