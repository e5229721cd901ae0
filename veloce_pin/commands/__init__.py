"""Sub-commands of ``veloce-pin``: one module each, discovered by :mod:`veloce_pin.cli`."""
