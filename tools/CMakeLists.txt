# One folder per command-line tool.
stewart_add_subdirectories()
