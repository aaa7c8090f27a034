"""The team bus's messages: the call codec and the collaboration codec (LCM structs), the
table of every decoder, the listeners every part shares, admission under a roster, the
team-bus log reader, and the opener that gives a config's team bus as one value
(transport, sealer, roster)."""
