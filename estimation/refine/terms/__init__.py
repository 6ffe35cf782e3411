"""The terms of each link's objective (eqs 13-14 and what this project adds)."""
