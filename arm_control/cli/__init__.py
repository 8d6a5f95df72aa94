"""arm-suite: the command-line client of arm_suite for machines without the ros2 CLI.

Every module of this package that defines ``add_arguments(parser)`` and ``run(args)`` is a
subcommand named after the module (``fk.py`` -> ``arm-suite fk``); its docstring's first line is
the one-line help, the rest (with an ``EXAMPLES`` string) the long help. ``run`` returns a
:class:`~arm_control.cli.common.Result` (JSON-able data and the text for people) or raises
:class:`~arm_control.cli.common.CliError`. Adding a command is adding one module.
"""
