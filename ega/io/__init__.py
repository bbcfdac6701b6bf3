"""Reading and writing ``ega``'s JSON file formats."""
