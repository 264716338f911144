"""MuJoCo side by side (``make bench-mujoco``): the machine of a locomata machine description in
MuJoCo, driven by the leg commands a host_sim run recorded.  A benchmark only: the simulator
never links or imports MuJoCo, and nothing of ``make test`` needs it (docs/simulator.md,
"MuJoCo side by side").

  mjcf.py   the machine description -> MJCF (pure Python, no MuJoCo needed)
  drive.py  host_sim's ternary actuator drive law and foot cam, per step (pure Python)
  run.py    the benchmark: host_sim --bench --trace, the MuJoCo replay, the timings
"""
