"""Command groups of the CLI; each module exposes ``register(app)``.

Modules here only parse arguments, call one library function and print its result.
"""
