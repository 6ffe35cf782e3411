"""One module per command-line verb; each defines ``register(subparsers)``.

:mod:`hitogata.cli` discovers the modules here, so a new verb is a new file; they import
what they share from :mod:`hitogata.cli_util`. The package itself exports no names.
"""

__all__: list[str] = []
