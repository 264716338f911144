"""The project's tests as one package tree, so that every test module and tool imports
another by its full name (``tests.m0.emulator``, ``tests.python.gaitgen``) with no
``sys.path`` edits: pytest puts the repository root on the path (the first folder up
without an ``__init__.py``); ``python -m tests.m0.run_unity`` runs from the root."""
