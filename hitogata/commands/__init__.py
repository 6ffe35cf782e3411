"""One module per command-line verb; each defines ``register(subparsers)``.

:mod:`hitogata.cli` discovers the modules here, so a new verb is a new file.
"""
