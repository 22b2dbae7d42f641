"""Processing provider ``riverflow``: one thin module per toolbox step."""
