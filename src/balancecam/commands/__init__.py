"""Sub-commands of ``balancecam``; one module each, discovered by :mod:`balancecam.cli`.

A module defines ``register(subparsers)`` which adds its parser and sets
``func`` to a callable ``run(args) -> int``.
"""
