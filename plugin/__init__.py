"""Desktop GUI of RiverFlow: menu, toolbar, dependency check, About box."""
