"""What the engine asks of the cell's world: queries, pointing, places (person, free spots, hand-over)."""
