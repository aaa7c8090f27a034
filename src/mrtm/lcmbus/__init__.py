"""The LCM edge: the team bus and Tank's local bus over LCM, and the wire codec."""
