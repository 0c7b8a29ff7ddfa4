"""Helpers shared by several test folders (``from support.ports import ...``)."""
