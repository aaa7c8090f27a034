"""Who may read and who may speak on the team bus: the signed envelope (team key or each
robot's own Ed25519 identity), key files, the team roster, and the sealing of visitors'
personal data. Below the wire's message formats, above the bare transports
(``mrtm.teambus``)."""
