"""hmrl."""
