"""The subcommands of ``scheetah``: each module adds its parsers and the functions they call."""
