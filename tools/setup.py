"""The C part of the locomata package (the metadata is in pyproject.toml).

``locomata._candump`` is the candump -l line scanner behind ``locomata analyze``'s fast
reader (:mod:`locomata.readers.candump`).  ``make venv`` builds it with the project's C
warnings as errors (it passes them in ``LOCOMATA_CFLAGS``).  With ``LOCOMATA_NO_EXT=1`` it is
not built and ``analyze`` reads candump logs with python-can (:mod:`locomata.readers.pycan`),
which gives the same results, about 70x more slowly.
"""

import os
import shlex

from setuptools import Extension, setup

cflags = shlex.split(os.environ.get("LOCOMATA_CFLAGS", "-std=c11"))
ext = Extension("locomata._candump", ["locomata/_candump.c"], extra_compile_args=[*cflags, "-O3"])
setup(ext_modules=[] if os.environ.get("LOCOMATA_NO_EXT") else [ext])
