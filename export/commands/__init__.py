"""One module per ``strainwave`` sub-command.

Each module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``.
Modules import their heavy dependencies (build123d, manifold3d, matplotlib) inside ``run`` so
that building the argument parser stays cheap and ``strainwave solve`` never loads a CAD
kernel.
"""

#: Sub-command modules, in the order ``strainwave --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = ("init", "solve", "analyze", "build", "check", "verify",
                                     "design", "sweep", "presets")
