"""The Zenoh edge: the team bus over Zenoh where LCM multicast cannot reach."""
