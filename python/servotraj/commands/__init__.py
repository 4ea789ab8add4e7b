"""One module per CLI subcommand; each provides ``register(subparsers)``."""
