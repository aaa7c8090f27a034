"""The MRTM itself, transport-neutral: config, request/reply, registry and calls."""
