"""locomata: R. B. McGhee's finite-state theory of legged locomotion, made exact and executable.

Subpackages and modules:
    locomata.theory       exact gait theory (Definitions 1-16, Theorems 1-8) with fractions.Fraction
    locomata.cli          the ``locomata`` command line (``python -m locomata``)
    locomata.dbc          the CAN protocol's DBC, loaded with cantools
    locomata.record       capture from any python-can interface
    locomata.readers      CAN log readers (python-can, the compiled candump scanner, the DBC layout)
    locomata.footfall     footfall tables
    locomata.tracks       per-leg state functions from frames or tables
    locomata.reconstruct  debounce, merge, cycles, segments, measured gaits
    locomata.report       the analyze report (JSON and text)
    locomata.pipeline     file -> tracks -> gait (analyze and diagram)
    locomata.diagram      Hildebrand's gait diagram
"""

__version__ = "0.1.0"
