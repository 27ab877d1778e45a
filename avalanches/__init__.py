"""The ``avalanches`` application: the command line over theory, the simulators, the
verification suite and the figures (``avalanches --help`` or ``python -m avalanches``)."""

__all__: list[str] = []
