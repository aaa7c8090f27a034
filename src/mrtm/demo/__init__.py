"""``make demo``: a day of reception and tours with every part a real process."""
