"""The leg states ``locomata analyze --source`` reconstructs, and where each comes from."""

#: The sources, ``--source``'s choices (the first is the default).
SOURCES = ("contact", "command", "hbits")

#: What each source reads (the ``--source`` help and the text report say it).
SOURCE_HELP = {
    "contact": "LEG_FB contact bit of each leg (the feet: 1 = on the ground = state 0)",
    "command": "CTRL_STATUS legs byte (the controller's commanded leg states, its gait row)",
    "hbits": "LEG_FB hip feedback h1 h2 h3 (transfer = the return stroke, see docs/tools.md)",
}
