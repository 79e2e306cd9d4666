"""Subcommands of the ``vertexmix`` command line (one module each; see ``vertexmix.cli``)."""
