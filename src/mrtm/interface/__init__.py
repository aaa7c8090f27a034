"""The Robot Guide Interface (paper §5.1): a live web page of the robots, their groups,
tours and coverage, where an operator changes a guide's topics and its participants."""
