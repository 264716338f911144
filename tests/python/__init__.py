"""pytest suite (make pytest): the Python package, the CLI and the tools of tests/."""
